//! `vdsim plot`: chosen columns of one or more history.csv files.

use crate::Failure;
use crate::args::FigureArgs;
use anyhow::{Context, anyhow};
use std::path::{Path, PathBuf};
use vdsim::History;
use vdsim_io::{read_history, write_atomic};
use vdsim_plot::{FigureOptions, Format, columns_figure};

/// A legend name for a history file: its folder's name for `history.csv`,
/// otherwise its stem.
fn file_label(path: &Path) -> String {
    let stem = path.file_stem().map_or(String::new(), |s| s.to_string_lossy().into_owned());
    match path.parent().and_then(|d| d.file_name()) {
        Some(dir) if stem == "history" => dir.to_string_lossy().into_owned(),
        _ => stem,
    }
}

pub fn plot(files: &[PathBuf], y: &[String], x: &str, out: &Path, figures: &FigureArgs) -> Result<(), Failure> {
    let format = match out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("png") => Format::Png,
        Some("svg") => Format::Svg,
        _ => return Err(Failure::input(anyhow!("`--out {}` must end in .png or .svg", out.display()))),
    };
    let columns: Vec<String> = y.iter().map(|c| c.trim().to_string()).filter(|c| !c.is_empty()).collect();
    if columns.is_empty() {
        return Err(Failure::input(anyhow!("`--y` names no column")));
    }
    let mut histories: Vec<(String, History)> = Vec::new();
    for path in files {
        let h = read_history(path).map_err(Failure::input)?;
        for name in columns.iter().map(String::as_str).chain([x]) {
            if h.column(name).is_none() {
                let available: Vec<&str> = h.columns().iter().map(|q| q.name.as_str()).collect();
                return Err(Failure::input(anyhow!(
                    "{} has no column `{name}`; its columns are: {}",
                    path.display(),
                    available.join(", ")
                )));
            }
        }
        histories.push((file_label(path), h));
    }
    let refs: Vec<(String, &History)> = histories.iter().map(|(l, h)| (l.clone(), h)).collect();
    let figure = columns_figure(&refs, &columns, x, FigureOptions { degrees: figures.degrees(false) });
    let bytes = figure.render(format, figures.size).map_err(Failure::run)?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create folder {}", dir.display()))
            .map_err(Failure::input)?;
    }
    write_atomic(out, |w| w.write_all(&bytes)).map_err(Failure::input)?;
    println!("wrote {}", out.display());
    Ok(())
}

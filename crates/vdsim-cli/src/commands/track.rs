//! `vdsim track FILE`: a track's length, widths and curvature, and its
//! figure.

use super::{figure_format, make_output_folder, print_written, write_figures};
use crate::Failure;
use crate::args::TrackArgs;
use std::path::{Path, PathBuf};
use vdsim::display::short;
use vdsim::path::track::{Track, curvature_range, describe};

/// The lines `vdsim track` prints about `track` (read from `file`).
pub fn summary(file: &Path, track: &Track) -> String {
    let (_, _, w_right, w_left) = track.points();
    let range = |w: &[f64]| w.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
    let total: Vec<f64> = w_right.iter().zip(w_left).map(|(r, l)| r + l).collect();
    let ((t0, t1), (r0, r1), (l0, l1)) = (range(&total), range(w_right), range(w_left));
    let (k0, k1) = curvature_range(track);
    let (_, _, _, kappa) = track.centre().samples();
    let tightest = (0..kappa.len()).max_by(|&a, &b| kappa[a].abs().total_cmp(&kappa[b].abs())).unwrap_or(0);
    let s = tightest as f64 * track.centre().spacing();
    let m = |x: f64| short((x * 100.0).round() / 100.0);
    format!(
        "{}: {}\n  width {} to {} m (to the right {} to {} m, to the left {} to {} m)\n  \
         curvature {} to {} 1/m; tightest radius {} m at s = {} m",
        file.display(),
        describe(track),
        m(t0),
        m(t1),
        m(r0),
        m(r1),
        m(l0),
        m(l1),
        short((k0 * 1e4).round() / 1e4),
        short((k1 * 1e4).round() / 1e4),
        m(1.0 / kappa[tightest].abs().max(1e-12)),
        m(s),
    )
}

/// Reads, prints and draws the track.
pub fn track(args: &TrackArgs) -> Result<(), Failure> {
    let track = vdsim_io::track_csv::read_track(&args.file, !args.open).map_err(Failure::input)?;
    println!("{}", summary(&args.file, &track));
    let Some(format) = figure_format(args.plot) else { return Ok(()) };
    let stem = args.file.file_stem().map_or("track".into(), |s| s.to_string_lossy().into_owned());
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("vdsim-out").join(format!("{stem}-track")));
    make_output_folder(&out)?;
    let figure = vdsim_plot::track_figures::track_figure(&track, &format!("track {stem}: {}", describe(&track)));
    let (files, _) = write_figures(&out, &[figure], format, args.figures.size).map_err(Failure::run)?;
    print_written(&out, &files);
    Ok(())
}

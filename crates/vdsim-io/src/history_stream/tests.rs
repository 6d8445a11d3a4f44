//! The unit tests of `history_stream`.

use super::*;

fn columns() -> Vec<Quantity> {
    vec![Quantity::new("t", "s", "time"), Quantity::new("x", "m", "x"), Quantity::new("v", "m/s", "v")]
}

fn row(k: usize) -> [f64; 3] {
    let t = k as f64 * 1e-3;
    [t, (t * 7.0).sin() * 1e3 + if k == 100_003 { 5e6 } else { 0.0 }, -(t * 3.0).cos()]
}

#[test]
fn streamed_files_equal_the_whole_historys_across_blocks() {
    let n = 2 * BLOCK_ROWS + 4321;
    let mut whole = History::new();
    whole.begin(&columns(), n);
    let dir = tempfile::tempdir().unwrap();
    let mut stream = HistoryStream::new(dir.path(), OutputFormat::Both, 50, &columns()[1..2]);
    stream.begin(&columns(), n);
    for k in 0..n {
        whole.record(&row(k));
        stream.record(&row(k));
    }
    stream.finish();
    assert_eq!(stream.state_samples().columns().len(), 2, "t and the state x");
    assert_eq!(stream.state_samples().column("t").unwrap().last(), Some(&row(n - 1)[0]), "the last row sampled");
    let tail = stream.commit().unwrap();
    let mut expected = Vec::new();
    crate::write_history_to(&whole, &mut expected).unwrap();
    assert_eq!(std::fs::read(dir.path().join("history.csv")).unwrap(), expected);
    let back = crate::read_history_parquet(&dir.path().join("history.parquet")).unwrap();
    assert_eq!(back.column("x").unwrap(), whole.column("x").unwrap());
    assert_eq!(tail.len(), 50);
    assert_eq!(tail.column("t").unwrap(), &whole.column("t").unwrap()[n - 50..]);
    assert_eq!(tail.stats(), whole.stats(), "statistics over every row, the peak in the second block");
    let names: Vec<String> =
        std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    assert!(!names.iter().any(|n| n.contains(".tmp")), "{names:?}");
}

#[test]
fn a_kept_history_takes_the_statistics_the_writer_merged_and_they_are_its_own() {
    let n = 3 * BLOCK_ROWS + 77;
    let mut whole = History::new();
    whole.begin(&columns(), n);
    let dir = tempfile::tempdir().unwrap();
    let mut stream = HistoryStream::keeping_whole(dir.path(), OutputFormat::Parquet);
    stream.begin(&columns(), n);
    for k in 0..n {
        // A NaN in the first block, the peak (row 100,003 is past n) moved
        // into the third: merges across blocks decide both.
        let mut r = row(k);
        if k == 17 {
            r[2] = f64::NAN;
        }
        if k == 2 * BLOCK_ROWS + 5 {
            r[1] = 4e6;
        }
        whole.record(&r);
        stream.record(&r);
    }
    stream.finish();
    stream.settle();
    assert!(stream.stats_from_writer, "the writer's statistics handed over");
    assert_eq!(stream.history().unwrap().stats(), whole.stats());
    let kept = stream.commit().unwrap();
    assert_eq!(kept.stats(), whole.stats());
    assert_eq!(kept.stats().unwrap()[0].1.t_max, whole.column("t").unwrap()[2 * BLOCK_ROWS + 5]);
}

#[test]
fn a_thinned_runs_statistics_over_every_point_stay_those() {
    let dir = tempfile::tempdir().unwrap();
    let mut stream = HistoryStream::keeping_whole(dir.path(), OutputFormat::Parquet);
    stream.begin(&columns(), 10);
    for k in 0..10 {
        stream.record(&row(k));
    }
    let every = vec![ColumnStats { min: -9.0, t_min: 0.5, max: 9.0, t_max: 0.25, final_value: 1.0 }; 2];
    stream.every_point_stats(&every);
    stream.finish();
    stream.settle();
    let stats: Vec<ColumnStats> = stream.history().unwrap().stats().unwrap().into_iter().map(|s| s.1).collect();
    assert_eq!(stats, every);
    assert!(!stream.stats_from_writer);
}

#[test]
fn a_stream_dropped_without_commit_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let mut stream = HistoryStream::new(dir.path(), OutputFormat::Both, 50, &[]);
    stream.begin(&columns(), 10);
    stream.record(&row(0));
    drop(stream);
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn a_kept_history_is_written_while_recorded_and_returned_whole() {
    let n = 3 * BLOCK_ROWS + 77;
    let mut whole = History::new();
    whole.begin(&columns(), n);
    let dir = tempfile::tempdir().unwrap();
    // An earlier run's files, longer than this run's: written over, cut.
    std::fs::write(dir.path().join("history.csv"), "an earlier run's\n".repeat(200_000)).unwrap();
    std::fs::write(dir.path().join("history.parquet"), vec![7u8; 3 << 20]).unwrap();
    let mut stream = HistoryStream::keeping_whole(dir.path(), OutputFormat::Both);
    stream.begin(&columns(), n / 2); // fewer than come: the history grows
    for k in 0..n {
        whole.record(&row(k));
        stream.record(&row(k));
    }
    stream.finish();
    assert_eq!(stream.history().map(History::len), Some(n));
    let kept = stream.commit().unwrap();
    assert_eq!(kept.column("x"), whole.column("x"));
    assert_eq!(kept.stats(), whole.stats());
    let mut expected = Vec::new();
    crate::write_history_to(&whole, &mut expected).unwrap();
    assert_eq!(std::fs::read(dir.path().join("history.csv")).unwrap(), expected, "replaced, bit for bit");
    let back = crate::read_history_parquet(&dir.path().join("history.parquet")).unwrap();
    for name in ["t", "x", "v"] {
        assert_eq!(back.column(name), whole.column(name), "{name}");
    }
    let names: Vec<String> =
        std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    assert!(!names.iter().any(|n| n.contains(".tmp")), "{names:?}");
}

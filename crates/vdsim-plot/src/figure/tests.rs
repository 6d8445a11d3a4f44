//! The unit tests of `figure`.

use super::axes::*;
use super::ticks::*;
use super::*;

mod units {
    use super::*;

    #[test]
    fn decimation_keeps_extremes_and_ends() {
        let x: Vec<f64> = (0..100_000).map(|i| i as f64).collect();
        let mut y = vec![0.0; 100_000];
        y[51_234] = 5.0;
        y[77_777] = -3.0;
        let d = decimate(&x, &y, 500);
        assert!(d.len() < 2000);
        assert!(d.contains(&(51_234.0, 5.0)) && d.contains(&(77_777.0, -3.0)));
        assert_eq!(d.first(), Some(&(0.0, 0.0)));
        assert_eq!(d.last(), Some(&(99_999.0, 0.0)));
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(tick(4000.0, 8000.0), "4000");
        assert_eq!(tick(-0.0000000001, 0.3), "0");
        assert_eq!(tick(0.15, 0.3), "0.15");
        assert_eq!(tick(0.05, 0.2), "0.05");
        assert_eq!(tick(2.5, 3.0), "2.5");
        assert_eq!(tick(1.5e7, 2e7), "1.50e7");
    }

    #[test]
    fn ranges_wider_than_f64_or_narrower_than_its_resolution_stay_finite() {
        // Before: +-1e308 gave an infinite span, and the tick computation hung.
        let (lo, hi) = padded((-1e308, 1e308));
        assert!(lo.is_finite() && hi.is_finite() && lo < hi, "{lo} {hi}");
        let (lo, hi) = padded((0.0, 1e-310));
        assert!(hi - lo > 0.1, "{lo} {hi}");
        let (lo, hi) = padded((f64::MAX, f64::MAX));
        assert!(lo.is_finite() && hi.is_finite() && lo < hi, "{lo} {hi}");
    }

    #[test]
    fn constant_data_gets_a_visible_range() {
        let (lo, hi) = padded((4846.5, 4846.5));
        assert!(lo < 4846.5 && hi > 4846.5);
        let (lo, hi) = padded((0.0, 0.0));
        assert!(lo < 0.0 && hi > 0.0);
    }
}

mod render {
    use super::*;

    fn figure() -> Figure {
        let x: Vec<f64> = (0..500).map(|i| i as f64 * 0.01).collect();
        let y: Vec<f64> = x.iter().map(|t| t.sin()).collect();
        Figure {
            title: "A title".into(),
            x_label: "t [s]".into(),
            panels: vec![Panel {
                y_label: "r [rad/s]".into(),
                series: vec![
                    Series {
                        label: "one".into(),
                        x: x.clone(),
                        y: y.clone(),
                        color: (0, 0, 255),
                        stroke: Stroke::Solid,
                    },
                    Series { label: "two".into(), x, y, color: (255, 0, 0), stroke: Stroke::Dashed },
                ],
                ..Panel::default()
            }],
        }
    }

    #[test]
    fn extreme_data_render_in_finite_time() {
        // Before: data spanning more than f64::MAX hung the tick computation.
        for (lo, hi) in [(-1e308, 1e308), (-f64::MAX, f64::MAX), (0.0, 5e-324), (1e-300, 2e-300)] {
            let mut f = figure();
            f.panels[0].series[0].y = vec![lo, hi, lo, f64::NAN, f64::INFINITY];
            f.panels[0].series[0].x = vec![0.0, 1.0, 2.0, 3.0, 4.0];
            f.panels[0].series[1].x = vec![lo, hi];
            f.panels[0].series[1].y = vec![0.0, 1.0];
            assert!(f.render(Format::Png, Size { width: 320, height: 240 }).is_ok(), "{lo} {hi}");
            assert!(f.render(Format::Svg, Size { width: 320, height: 240 }).is_ok(), "{lo} {hi}");
        }
    }

    #[test]
    fn png_has_the_requested_size() {
        let bytes = figure().render(Format::Png, Size { width: 640, height: 480 }).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(&bytes[12..16], b"IHDR");
        let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        assert_eq!((w, h), (640, 480));
    }

    #[test]
    fn svg_keeps_title_labels_and_legend_as_text() {
        let svg = String::from_utf8(figure().render(Format::Svg, Size::default()).unwrap()).unwrap();
        assert!(svg.contains("width=\"1200\"") && svg.contains("height=\"800\""));
        // plotters writes each text element's content on a line of its own.
        for text in ["A title", "t [s]", "r [rad/s]", "one", "two"] {
            assert!(svg.lines().any(|l| l.trim() == text), "SVG lacks the text {text}");
        }
    }

    #[test]
    fn svg_names_no_font_it_does_not_carry() {
        let svg = String::from_utf8(figure().render(Format::Svg, Size::default()).unwrap()).unwrap();
        let declared: Vec<&str> = svg
            .split("@font-face")
            .skip(1)
            .filter(|rule| rule.contains("src: url(data:font/ttf;base64,"))
            .filter_map(|rule| rule.split("font-family: \"").nth(1)?.split('"').next())
            .collect();
        assert_eq!(declared, [crate::font::FONT]);
        let used: std::collections::BTreeSet<&str> =
            svg.split("font-family=\"").skip(1).filter_map(|s| s.split('"').next()).collect();
        assert!(!used.is_empty(), "the figure has text");
        for family in used {
            assert!(declared.contains(&family), "the SVG names the font {family}, which it does not carry");
        }
        assert!(!svg.contains("sans-serif"));
    }

    #[test]
    fn a_long_legend_never_widens_the_data_axis() {
        // Eight long entries over data that fill every corner: the legend
        // goes outside, and the axes stay the data's padded range (before:
        // the y axis grew to 4x the data to make room inside).
        let x: Vec<f64> = (0..200).map(|i| i as f64 / 10.0).collect();
        let series: Vec<Series> = (0..8)
            .map(|k| Series {
                label: format!("run number {k} with a long label: fiala tire, Fz = 4847 N"),
                x: x.clone(),
                y: x.iter().map(|t| (t + k as f64).sin() * 26_000.0).collect(),
                color: (0, 0, 0),
                stroke: Stroke::Solid,
            })
            .collect();
        let panel = Panel { series, ..Panel::default() };
        let a = axes(&panel, (1200, 400), 1.0);
        assert!(a.labelled && a.corner.is_none(), "the legend goes outside");
        let data = range(panel.series.iter().flat_map(|s| s.y.iter().copied())).unwrap();
        let span = data.1 - data.0;
        assert!(a.yr.0 <= data.0 && a.yr.1 >= data.1, "the data lie inside the axis");
        assert!(a.yr.1 - a.yr.0 <= 1.25 * span, "axis {:?} for data {data:?}", a.yr);
        // And it renders, with the legend's labels present.
        let f = Figure { title: "t".into(), x_label: "x".into(), panels: vec![panel] };
        let svg = String::from_utf8(f.render(Format::Svg, Size::default()).unwrap()).unwrap();
        assert!(svg.contains("run number 7 with a long label"));
    }

    #[test]
    fn ticks_are_round_and_log_axes_tick_each_decade() {
        let (major, minor) = linear_ticks((-0.3, 7.4), 5);
        assert_eq!(major, [0.0, 2.0, 4.0, 6.0]);
        assert!(minor.len() > major.len());
        assert!(enough_ticks((0.0, 1.05), 2).0.len() >= 3);
        let (major, minor) = log_ticks((-2.0, 1.0));
        assert_eq!(major, [-2.0, -1.0, 0.0, 1.0]);
        assert_eq!(minor.len(), 3 * 8);
        assert_eq!([log_tick(-2.0), log_tick(0.0), log_tick(1.0), log_tick(2f64.log10())], ["0.01", "1", "10", "2"]);
    }

    #[test]
    fn the_legend_avoids_the_data() {
        // A sine fills the middle; some corner is free.
        let f = figure();
        let p = &f.panels[0];
        let corner = free_corner(&p.series, (0.0, 5.0), (-1.1, 1.1), (0.2, 0.15));
        assert!(corner.is_some());
        // A line across the whole top leaves only the bottom corners.
        let flat = vec![Series {
            label: "flat".into(),
            x: vec![0.0, 5.0],
            y: vec![1.0, 1.0],
            color: (0, 0, 0),
            stroke: Stroke::Solid,
        }];
        let corner = free_corner(&flat, (0.0, 5.0), (-1.1, 1.1), (0.2, 0.15));
        assert!(matches!(corner, Some(SeriesLabelPosition::LowerRight)));
    }
}

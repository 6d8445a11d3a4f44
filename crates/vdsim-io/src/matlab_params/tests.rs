//! The unit tests of `matlab_params`.

use super::*;

fn parse(text: &str) -> Result<MatlabParams, MatlabError> {
    MatlabParams::parse(text, "params.m")
}

fn value(text: &str) -> MatlabValue {
    parse(&format!("vehicle.x = {text};")).unwrap().fields.remove(0).value
}

#[test]
fn the_handouts_lines_read_as_matlab_reads_them() {
    assert_eq!(value("1737"), MatlabValue::Number(1737.0));
    assert_eq!(value("2*pi/180"), MatlabValue::Number(2.0 * std::f64::consts::PI / 180.0));
    assert_eq!(value("[90000; 90000; 108000; 108000]"), MatlabValue::Vector(vec![9e4, 9e4, 1.08e5, 1.08e5]));
    assert_eq!(value("{'bike'}"), MatlabValue::Text("bike".into()));
    assert_eq!(value("'it''s'"), MatlabValue::Text("it's".into()));
    assert_eq!(value("-2^2"), MatlabValue::Number(-4.0)); // MATLAB: -(2^2)
    assert_eq!(value("2^-1"), MatlabValue::Number(0.5));
    assert_eq!(value("[1 -2]"), MatlabValue::Vector(vec![1.0, -2.0])); // two elements
    assert_eq!(value("[1 - 2]"), MatlabValue::Vector(vec![-1.0])); // one
    assert_eq!(value("[1-2, 3]"), MatlabValue::Vector(vec![-1.0, 3.0]));
    assert_eq!(value("[1 2 3]*2"), MatlabValue::Vector(vec![2.0, 4.0, 6.0]));
    assert_eq!(value("deg2rad(2)"), MatlabValue::Number(2f64.to_radians()));
    assert_eq!(value(".5e-1"), MatlabValue::Number(0.05));
    assert_eq!(value("true"), MatlabValue::Bool(true));
}

#[test]
fn variables_and_earlier_fields_serve_later_lines() {
    let p = parse("deg = pi/180;\nvehicle.a = 1.168;\nvehicle.b = 1.541;\nvehicle.L = vehicle.a + vehicle.b;\ndriver.deltaf = 2*deg; % rad").unwrap();
    let names: Vec<String> = p.fields.iter().map(|f| format!("{}.{}", f.section, f.key)).collect();
    assert_eq!(names, ["vehicle.a", "vehicle.b", "vehicle.L", "driver.deltaf"]);
    assert_eq!(p.fields[2].value, MatlabValue::Number(1.168 + 1.541));
    assert_eq!(p.fields[3].comment.as_deref(), Some("rad"));
}

#[test]
fn anything_else_is_refused_with_its_line() {
    for (text, line, says) in [
        ("vehicle.m = 1737;\nfor i = 1:3", 2, "`for i` is no name"),
        ("vehicle.m = 1737;\n\nplot(t, r)", 3, "is no assignment"),
        ("simulation.tmodel = {'linear', 'fiala_lat'}", 1, "a cell of 2 names ('linear', 'fiala_lat')"),
        ("vehicle.I = [1 2; 3 4]", 1, "a matrix (2 rows of 2)"),
        ("vehicle.tire.B = 10", 1, "two structs deep"),
        ("vehicle.m = mass", 1, "`mass` is not set on an earlier line"),
        ("vehicle.m = load('m.mat')", 1, "`load(...)` is a call"),
        ("vehicle.x = [1 2 3]'", 1, "a transpose"),
        ("vehicle.name = 'sedan", 1, "not closed"),
        ("vehicle.m = 1737 1800", 1, "`1800` after the value"),
        ("vehicle.m = ", 1, "nothing after `=`"),
        ("if vehicle.m == 3", 1, "is no assignment"),
    ] {
        let e = parse(text).unwrap_err();
        assert_eq!(e.line, line, "{text}: {e}");
        assert!(e.to_string().contains(says), "{text}: {e}");
        assert!(e.to_string().starts_with(&format!("params.m:{line}: ")), "{e}");
    }
}

#[test]
fn the_toml_holds_the_values_as_written() {
    let p =
        parse("vehicle.m = 1737; % kg\nsimulation.vmodel = {'bike'};\nvehicle.Ca = [1.5e5 2e5];\nvehicle.m = 1800;")
            .unwrap();
    let text = p.to_toml("params.m");
    let table: toml::Table = text.parse().unwrap();
    assert_eq!(table["vehicle"]["m"].as_integer(), Some(1800));
    assert_eq!(table["simulation"]["vmodel"].as_str(), Some("bike"));
    assert_eq!(table["vehicle"]["Ca"].as_array().unwrap().len(), 2);
    assert!(text.contains("m = 1800  # kg"), "{text}");
    assert!(text.find("[vehicle]").unwrap() < text.find("[simulation]").unwrap());
}

use proptest::prelude::Strategy as _;

proptest::proptest! {
    #[test]
    fn any_text_gives_fields_or_an_error_and_the_toml_parses(
        text in proptest::prop_oneof![
            "(?s).{0,200}",
            proptest::collection::vec("[a-z]{1,3}\\.[a-zA-Z_]{1,3} = [-+*/^()\\[\\];,{}' 0-9.a-z%\r\x01\t]{0,30}", 0..8)
                .prop_map(|lines| lines.join("\n")),
            // Plain values with any comment (a control character in a
            // comment once made TOML no parser reads).
            proptest::collection::vec("[a-z]{1,3}\\.[a-z]{1,3} = [0-9]{1,3}; ?%(?s).{0,10}", 0..6)
                .prop_map(|lines| lines.join("\n")),
        ]
    ) {
        if let Ok(p) = MatlabParams::parse(&text, "p.m") {
            let toml = p.to_toml("p.m");
            proptest::prop_assert!(toml.parse::<toml::Table>().is_ok(), "{}", toml);
        }
    }

    #[test]
    fn numbers_come_back_from_the_toml_to_15_digits(x in proptest::num::f64::NORMAL) {
        let p = MatlabParams::parse(&format!("vehicle.x = {x:e};"), "p.m").unwrap();
        let t: toml::Table = p.to_toml("p.m").parse().unwrap();
        let back = t["vehicle"]["x"].as_float().or(t["vehicle"]["x"].as_integer().map(|i| i as f64)).unwrap();
        // To the 15 significant digits the TOML keeps.
        proptest::prop_assert!((back - x).abs() <= 5e-15 * x.abs(), "{} for {}", back, x);
    }
}

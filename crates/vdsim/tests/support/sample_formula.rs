// Included (`include!`) by the tests and the benches that need the sample
// tire: they read it without `vdsim-io`.

/// The Magic Formula 5.2 of the sample property file
/// `examples/tires/sedan-245-40R18.tir` (its `KEY = number` lines; `$`
/// starts a comment).
fn sample_formula() -> vdsim::tire::pacejka::MagicFormula {
    let text = include_str!("../../../../examples/tires/sedan-245-40R18.tir");
    let values: std::collections::HashMap<String, f64> = text
        .lines()
        .filter_map(|l| {
            let (k, v) = l.split('$').next()?.split_once('=')?;
            Some((k.trim().to_string(), v.trim().parse().ok()?))
        })
        .collect();
    let version = vdsim::tire::pacejka::Version::Mf52;
    vdsim::tire::pacejka::MagicFormula::from_keys(&|k| values.get(k).copied(), version).expect("the sample file").0
}

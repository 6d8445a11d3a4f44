//! `docs/keys.md` is made from the key definitions, and stays so.

#[test]
fn the_keys_page_is_the_key_definitions() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/keys.md");
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == vdsim::explain::keys_markdown(),
        "docs/keys.md is not the key definitions' page: run `cargo run --release -p vdsim-cli -- explain keys --markdown > docs/keys.md`"
    );
}

#[test]
fn every_key_is_explained_by_its_dotted_name_and_a_typo_gets_the_closest() {
    for key in vdsim::catalogue::all() {
        let text = vdsim::explain::key_text(&key.dotted()).unwrap_or_else(|| panic!("{}", key.dotted()));
        assert!(text.contains(key.doc), "{}: {text}", key.dotted());
    }
    assert!(vdsim::explain::key_text("driver.deltaf_deg").is_some_and(|t| t.contains("after the step")));
    match vdsim::explain::lookup("vehicle.mu_peek") {
        vdsim::explain::Lookup::Unknown { closest } => {
            assert_eq!(closest.first().map(String::as_str), Some("vehicle.mu_peak"))
        }
        other => panic!("{other:?}"),
    }
}

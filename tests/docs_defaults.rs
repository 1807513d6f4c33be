//! The parameter tables of the documentation are the code's defaults: every field of `SimConfig`
//! (docs/model.md) and `DesignConfig` (docs/design-method.md) is listed once, with the value of
//! `Default`.
use std::collections::BTreeMap;

use softfold::design::DesignConfig;
use softfold::sim::SimConfig;

/// The `| field | unit | default | meaning |` rows of `doc`'s first table headed so.
fn documented(doc: &str) -> BTreeMap<String, String> {
    let text = std::fs::read_to_string(doc).unwrap();
    let mut rows = BTreeMap::new();
    let mut in_table = false;
    for line in text.lines() {
        if line.starts_with("| field | unit | default |") {
            in_table = true;
            continue;
        }
        if !in_table || line.starts_with("|---") {
            continue;
        }
        if !line.starts_with('|') {
            break;
        }
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let field = cells[1].trim_matches('`').to_string();
        assert!(
            rows.insert(field.clone(), cells[3].to_string()).is_none(),
            "{doc}: {field} twice"
        );
    }
    assert!(!rows.is_empty(), "{doc} has no parameter table");
    rows
}

/// A documented default as JSON: numbers (also `a/b`), `true`/`false`, or JSON as written.
fn parse(value: &str) -> serde_json::Value {
    if let Some((a, b)) = value.split_once('/') {
        let (a, b): (f64, f64) = (a.trim().parse().unwrap(), b.trim().parse().unwrap());
        return serde_json::json!(a / b);
    }
    serde_json::from_str(value.trim_matches('`'))
        .unwrap_or_else(|_| panic!("cannot read the documented default {value:?}"))
}

fn same(documented: &serde_json::Value, actual: &serde_json::Value) -> bool {
    match (documented.as_f64(), actual.as_f64()) {
        (Some(a), Some(b)) => (a - b).abs() <= 1e-12 * b.abs().max(1.0),
        _ => documented == actual,
    }
}

fn check(doc: &str, defaults: serde_json::Value, skip: &[&str]) {
    let rows = documented(doc);
    let defaults = defaults.as_object().unwrap();
    for (field, value) in defaults {
        if skip.contains(&field.as_str()) {
            continue;
        }
        let written = rows
            .get(field)
            .unwrap_or_else(|| panic!("{doc} does not document {field}"));
        assert!(
            same(&parse(written), value),
            "{doc}: {field} is documented as {written}, its default is {value}"
        );
    }
    for field in rows.keys() {
        assert!(
            defaults.contains_key(field),
            "{doc} documents {field}, which is not a parameter"
        );
    }
}

#[test]
fn the_simulation_parameters_are_documented_with_their_defaults() {
    check(
        "docs/model.md",
        serde_json::to_value(SimConfig::default()).unwrap(),
        &[],
    );
}

#[test]
fn the_design_parameters_are_documented_with_their_defaults() {
    // `sim` is the simulation table's, with the design's own protocol (documented beside it).
    check(
        "docs/design-method.md",
        serde_json::to_value(DesignConfig::default()).unwrap(),
        &["sim"],
    );
}

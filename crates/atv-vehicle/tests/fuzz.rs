//! A property-based fuzz of the vehicle-file parsers: `parse_raw`, `load` and `Override`.
//!
//! Vehicle files and `--set` overrides come straight from users, and the architecture
//! promises that bad input is an error with a message, never a panic (a panic reachable
//! from a file or a flag is a bug). This file feeds the parsers:
//!
//! - arbitrary bytes (lossily decoded), arbitrary strings and JSON-like character soup;
//! - the paper's file with random single-character deletions, insertions and replacements
//!   (reaching serde_json's syntax errors, the schema's errors and validation);
//! - the paper's file with one JSON value replaced by an arbitrary one, or an array
//!   element removed or duplicated (wrong types, wrong unit and joint counts, extreme
//!   numbers reaching validation);
//! - arbitrary override text and well-formed overrides of every field of the file with
//!   awkward values, applied to the paper vehicle.
//!
//! Each must return `Ok` or an error whose message is non-empty (and, for syntax errors,
//! points inside the text). The case count is 512 per property; raise it for a longer
//! fuzz with `PROPTEST_CASES=20000 cargo test -p atv-vehicle --test fuzz --release`.

use atv_vehicle::{Override, PAPER_VEHICLE_JSON, Vehicle, VehicleError, load, parse_raw};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use serde_json::Value;

/// 512 cases per property unless `PROPTEST_CASES` says otherwise.
fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|text| text.parse().ok())
        .unwrap_or(512);
    ProptestConfig {
        cases,
        // Failures are kept as plain #[test] regressions in this file, not in a
        // proptest-regressions file next to it.
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Characters that matter to JSON and to override paths, plus a few awkward ones.
const SPECIAL: &[char] = &[
    '{',
    '}',
    '[',
    ']',
    ':',
    ',',
    '"',
    '\\',
    '.',
    '-',
    '+',
    'e',
    'E',
    '0',
    '1',
    '9',
    ' ',
    '\n',
    '\t',
    '=',
    '*',
    '_',
    'n',
    't',
    'f',
    '\0',
    'é',
    '°',
    '\u{feff}',
    '\u{10ffff}',
];

fn special_char() -> impl Strategy<Value = char> {
    prop_oneof![
        3 => proptest::sample::select(SPECIAL),
        1 => any::<char>(),
    ]
}

/// Checks that a load result is `Ok` or an error with a usable message; returns whether
/// it loaded.
fn check_result<T: std::fmt::Debug>(
    text: &str,
    result: &Result<T, VehicleError>,
) -> Result<bool, TestCaseError> {
    match result {
        Ok(_) => Ok(true),
        Err(error) => {
            let message = error.to_string();
            prop_assert!(!message.trim().is_empty(), "empty message for {error:?}");
            // Syntax errors point at a line of the text (line 1 for empty text).
            if let VehicleError::Syntax { line, .. } = error {
                let lines = text.matches('\n').count() + 1;
                prop_assert!(
                    *line >= 1 && *line <= lines,
                    "syntax error at line {line} of a {lines}-line text: {message}"
                );
            }
            // (The path may be empty: an unknown field whose key is "" is named "".)
            if let VehicleError::Schema {
                position: Some((line, _)),
                ..
            } = error
            {
                let lines = text.matches('\n').count() + 1;
                prop_assert!(*line <= lines, "schema error at line {line} of {lines}");
            }
            if let VehicleError::Invalid(errors) = error {
                prop_assert!(!errors.problems().is_empty());
                for problem in errors.problems() {
                    prop_assert!(message.contains(&problem.path));
                }
            }
            Ok(false)
        }
    }
}

/// Feeds one text to both entry points.
fn check_text(text: &str) -> Result<bool, TestCaseError> {
    let raw = parse_raw(text);
    check_result(text, &raw)?;
    let loaded = load(text, &[]);
    let ok = check_result(text, &loaded)?;
    // `load` is `parse_raw` then validation: it cannot succeed where parsing failed.
    prop_assert!(raw.is_ok() || !ok);
    if let (Ok(raw), Ok(vehicle)) = (&raw, &loaded) {
        prop_assert_eq!(&Vehicle::try_from(raw).expect("loaded above"), vehicle);
    }
    Ok(ok)
}

/// One single-character edit of a text held as characters.
#[derive(Debug, Clone)]
enum Edit {
    Delete(prop::sample::Index),
    Insert(prop::sample::Index, char),
    Replace(prop::sample::Index, char),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        any::<prop::sample::Index>().prop_map(Edit::Delete),
        (any::<prop::sample::Index>(), special_char()).prop_map(|(i, c)| Edit::Insert(i, c)),
        (any::<prop::sample::Index>(), special_char()).prop_map(|(i, c)| Edit::Replace(i, c)),
    ]
}

fn apply_edits(text: &str, edits: &[Edit]) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for edit in edits {
        match edit {
            Edit::Delete(at) if !chars.is_empty() => {
                chars.remove(at.index(chars.len()));
            }
            Edit::Insert(at, c) => {
                let at = at.index(chars.len() + 1);
                chars.insert(at, *c);
            }
            Edit::Replace(at, c) if !chars.is_empty() => {
                let at = at.index(chars.len());
                chars[at] = *c;
            }
            Edit::Delete(_) | Edit::Replace(..) => {}
        }
    }
    chars.into_iter().collect()
}

/// Every path in the paper file, containers and leaves, in override syntax.
fn paths(value: &Value, prefix: &str, out: &mut Vec<String>) {
    match value {
        Value::Object(map) => {
            for (key, child) in map {
                let path = if prefix.is_empty() {
                    key.clone()
                } else {
                    format!("{prefix}.{key}")
                };
                out.push(path.clone());
                paths(child, &path, out);
            }
        }
        Value::Array(items) => {
            for (index, child) in items.iter().enumerate() {
                let path = format!("{prefix}[{index}]");
                out.push(path.clone());
                paths(child, &path, out);
            }
        }
        _ => {}
    }
}

fn paper_tree() -> Value {
    serde_json::from_str(PAPER_VEHICLE_JSON).expect("the paper file is JSON")
}

fn paper_paths() -> Vec<String> {
    let mut out = Vec::new();
    paths(&paper_tree(), "", &mut out);
    out
}

/// Awkward values for a field, as override text.
fn value_text() -> impl Strategy<Value = String> {
    prop_oneof![
        proptest::sample::select(vec![
            "0",
            "-0",
            "1",
            "-1",
            "0.5",
            "64",
            "65",
            "2",
            "1e5",
            "100000.0001",
            "1e6",
            "1e308",
            "-1e308",
            "1e309",
            "5e-324",
            "1e-320",
            "4294967295",
            "4294967296",
            "18446744073709551615",
            "18446744073709551616",
            "NaN",
            "inf",
            "-inf",
            "infinity",
            "abc",
            "true",
            "null",
            "[]",
            "{}",
            "\"x\"",
            "1_000",
            "0x10",
            "+5",
            ".5",
            "5.",
            "1e",
            "--1",
            "90",
            "180",
            "180.0001",
            "-180",
            "33.52",
            "é",
        ])
        .prop_map(str::to_string),
        any::<f64>().prop_map(|x| format!("{x}")),
        any::<f64>().prop_map(|x| format!("{x:e}")),
        any::<u64>().prop_map(|x| x.to_string()),
        "[ -~]{1,12}",
    ]
}

/// A path of the paper file, sometimes with an index changed to another or to `[*]`, or
/// with a suffix appended.
fn path_text() -> impl Strategy<Value = String> {
    (
        proptest::sample::select(paper_paths()),
        prop_oneof![
            4 => Just(None),
            1 => Just(Some("[*]".to_string())),
            1 => (0_usize..4).prop_map(|i| Some(format!("[{i}]"))),
            1 => Just(Some("[99999999999999999999]".to_string())),
        ],
        prop_oneof![
            6 => Just(String::new()),
            1 => Just(".x".to_string()),
            1 => Just("[0]".to_string()),
            1 => Just("[*]".to_string()),
        ],
    )
        .prop_map(|(path, index, suffix)| {
            let path = match (index, path.find('[')) {
                (Some(index), Some(open)) => match path[open..].find(']') {
                    Some(close) => format!("{}{index}{}", &path[..open], &path[open + close + 1..]),
                    None => path,
                },
                _ => path,
            };
            format!("{path}{suffix}")
        })
}

/// Checks one override text: parsing never panics; when it parses, the parts are the
/// trimmed halves of the text and applying it to the paper vehicle never panics.
fn check_override(text: &str) -> Result<(), TestCaseError> {
    match text.parse::<Override>() {
        Err(error) => prop_assert!(!error.to_string().is_empty()),
        Ok(parsed) => {
            let (path, value) = text.split_once('=').expect("a parsed override has =");
            prop_assert_eq!(parsed.path(), path.trim());
            prop_assert_eq!(parsed.value(), value.trim());
            prop_assert_eq!(
                parsed.to_string(),
                format!("{}={}", path.trim(), value.trim())
            );
            let result = load(PAPER_VEHICLE_JSON, std::slice::from_ref(&parsed));
            check_result(PAPER_VEHICLE_JSON, &result)?;
        }
    }
    Ok(())
}

/// One structural change to the paper's JSON tree.
#[derive(Debug, Clone)]
enum TreeEdit {
    /// Replace the value at a path.
    Replace(String, Value),
    /// Remove the value at a path (a key from its object or an element from its array).
    Remove(String),
    /// Duplicate an array element in place.
    Duplicate(String),
}

fn json_value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        any::<f64>()
            .prop_map(|x| serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)),
        any::<i64>().prop_map(Value::from),
        any::<u64>().prop_map(Value::from),
        proptest::sample::select(vec![0.0, -0.0, 1e308, -1e308, 5e-324, 1e5, 1e6, 64.0, 65.0])
            .prop_map(Value::from),
        "[ -~]{0,8}".prop_map(Value::String),
    ];
    leaf.prop_recursive(3, 16, 4, |inner| {
        prop_oneof![
            proptest::collection::vec(inner.clone(), 0..4).prop_map(Value::Array),
            proptest::collection::btree_map("[a-z_]{1,8}", inner, 0..4)
                .prop_map(|map| Value::Object(map.into_iter().collect())),
        ]
    })
}

fn tree_edit() -> impl Strategy<Value = TreeEdit> {
    let path = proptest::sample::select(paper_paths());
    prop_oneof![
        3 => (path.clone(), json_value()).prop_map(|(p, v)| TreeEdit::Replace(p, v)),
        1 => path.clone().prop_map(TreeEdit::Remove),
        1 => path.prop_map(TreeEdit::Duplicate),
    ]
}

/// The value at a path like `units[1].suspension.arm_length_mm`, if it exists.
fn locate<'v>(root: &'v mut Value, path: &str) -> Option<&'v mut Value> {
    let mut node = root;
    for part in path.split('.') {
        let (name, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        node = node.get_mut(name)?;
        while let Some(close) = rest.find(']') {
            let index: usize = rest[1..close].parse().ok()?;
            node = node.get_mut(index)?;
            rest = &rest[close + 1..];
        }
    }
    Some(node)
}

fn apply_tree_edit(edit: &TreeEdit) -> String {
    let mut tree = paper_tree();
    let split = |path: &str| -> (String, String) {
        // The last step: `.key` or `[index]`.
        match (path.rfind('.'), path.rfind('[')) {
            (Some(dot), Some(open)) if open > dot => {
                (path[..open].to_string(), path[open..].to_string())
            }
            (Some(dot), _) => (path[..dot].to_string(), path[dot + 1..].to_string()),
            (None, Some(open)) => (path[..open].to_string(), path[open..].to_string()),
            (None, None) => (String::new(), path.to_string()),
        }
    };
    match edit {
        TreeEdit::Replace(path, value) => {
            if let Some(node) = locate(&mut tree, path) {
                *node = value.clone();
            }
        }
        TreeEdit::Remove(path) | TreeEdit::Duplicate(path) => {
            let (parent, last) = split(path);
            let parent_node = if parent.is_empty() {
                Some(&mut tree)
            } else {
                locate(&mut tree, &parent)
            };
            match (parent_node, last.strip_prefix('[')) {
                (Some(Value::Array(items)), Some(index)) => {
                    if let Some(index) = index.trim_end_matches(']').parse::<usize>().ok()
                        && index < items.len()
                    {
                        if matches!(edit, TreeEdit::Remove(_)) {
                            items.remove(index);
                        } else {
                            let copy = items[index].clone();
                            items.insert(index, copy);
                        }
                    }
                }
                (Some(Value::Object(map)), None) if matches!(edit, TreeEdit::Remove(_)) => {
                    map.remove(&last);
                }
                _ => {}
            }
        }
    }
    serde_json::to_string_pretty(&tree).expect("a JSON tree serialises")
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        check_text(&String::from_utf8_lossy(&bytes))?;
    }

    #[test]
    fn arbitrary_strings_never_panic(text in any::<String>()) {
        check_text(&text)?;
    }

    #[test]
    fn json_like_soup_never_panics(
        chars in proptest::collection::vec(special_char(), 0..256),
    ) {
        let text: String = chars.into_iter().collect();
        check_text(&text)?;
    }

    #[test]
    fn json_like_prefixes_of_the_schema_never_panic(
        cut in any::<prop::sample::Index>(),
        tail in proptest::collection::vec(special_char(), 0..16),
    ) {
        // A prefix of the paper file (cut anywhere) followed by junk.
        let chars: Vec<char> = PAPER_VEHICLE_JSON.chars().collect();
        let mut text: String = chars[..cut.index(chars.len() + 1)].iter().collect();
        text.extend(tail);
        // Some of these load (`…0.12\n  }` + `}` closes the file early, `0.1` + `9}}`
        // changes a number); the rest must explain why not.
        check_text(&text)?;
    }

    #[test]
    fn the_paper_file_with_random_edits_loads_or_explains(
        edits in proptest::collection::vec(edit(), 1..=3),
    ) {
        let text = apply_edits(PAPER_VEHICLE_JSON, &edits);
        check_text(&text)?;
    }

    #[test]
    fn the_paper_file_with_one_value_changed_loads_or_explains(edit in tree_edit()) {
        let text = apply_tree_edit(&edit);
        check_text(&text)?;
    }

    #[test]
    fn arbitrary_override_text_never_panics(text in any::<String>()) {
        check_override(&text)?;
    }

    #[test]
    fn override_like_text_never_panics(
        chars in proptest::collection::vec(special_char(), 0..48),
    ) {
        let text: String = chars.into_iter().collect();
        check_override(&text)?;
    }

    #[test]
    fn overrides_of_every_field_never_panic(path in path_text(), value in value_text()) {
        check_override(&format!("{path}={value}"))?;
        check_override(&format!(" {path} = {value} "))?;
    }
}

#[test]
fn the_paper_file_loads_and_its_paths_are_all_overridable() {
    assert!(load(PAPER_VEHICLE_JSON, &[]).is_ok());
    let paths = paper_paths();
    assert!(paths.contains(&"units[1].suspension.torsion_stiffness_n_m_per_rad".to_string()));
    assert!(paths.contains(&"joints[0].rear_cylinder.stroke_max_mm".to_string()));
    // Every leaf path, set to its own value, gives back the paper vehicle.
    let tree = paper_tree();
    for path in &paths {
        let mut copy = tree.clone();
        let Some(node) = locate(&mut copy, path) else {
            panic!("{path} does not resolve");
        };
        let text = match node {
            Value::Number(n) => n.to_string(),
            Value::String(s) => s.clone(),
            _ => continue,
        };
        let parsed: Override = format!("{path}={text}").parse().unwrap();
        let vehicle =
            load(PAPER_VEHICLE_JSON, &[parsed]).unwrap_or_else(|e| panic!("{path}={text}: {e}"));
        assert_eq!(vehicle, Vehicle::paper(), "{path}");
    }
}

#[test]
fn the_edit_helpers_do_what_they_say() {
    let text = apply_tree_edit(&TreeEdit::Remove("units[1]".to_string()));
    let error = load(&text, &[]).unwrap_err();
    assert!(error.to_string().contains("1 unit(s)"), "{error}");
    let text = apply_tree_edit(&TreeEdit::Duplicate("joints[0]".to_string()));
    let error = load(&text, &[]).unwrap_err();
    assert!(
        error
            .to_string()
            .contains("joints[1] = given: must be absent"),
        "{error}"
    );
    let text = apply_tree_edit(&TreeEdit::Replace(
        "units[0].mass_kg".to_string(),
        Value::from("heavy"),
    ));
    let error = load(&text, &[]).unwrap_err();
    assert!(error.to_string().contains("units[0].mass_kg"), "{error}");
    let text = apply_tree_edit(&TreeEdit::Remove("track.width_mm".to_string()));
    let error = load(&text, &[]).unwrap_err();
    assert!(
        error.to_string().contains("missing field `width_mm`"),
        "{error}"
    );
}

//! The core's layering, read from its source tree (src/lib.rs,
//! docs/architecture.md): src/ is a list of units, bottom-up (the files at
//! the top of src/ and the folders), and a unit uses only the units listed
//! before it; inside a folder, a file uses only the files its mod.rs lists
//! before it. So the graph of `crate::` paths is acyclic between folders
//! and between files, and an upward import fails here. Every module opens
//! with a `//!` line saying its one idea, and the lists name every module.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn read(path: &Path) -> String {
    fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The modules a module file's doc lists, in order: its lines
/// `//! - [`name`]` (`indent` spaces before the dash; lib.rs lists each
/// folder's modules under it, indented by two, as `folder::name`).
fn listed(text: &str, indent: usize) -> Vec<String> {
    let prefix = format!("//! {}- [`", " ".repeat(indent));
    text.lines()
        .filter_map(|l| l.strip_prefix(&prefix))
        .filter_map(|rest| rest.split_once('`').map(|(name, _)| name.to_string()))
        .collect()
}

/// The modules a file declares (`pub mod name;`, `mod name;`), in order.
fn declared(text: &str) -> Vec<String> {
    text.lines()
        .map(|l| l.trim())
        .filter_map(|l| {
            l.strip_prefix("pub mod ")
                .or_else(|| l.strip_prefix("mod "))
        })
        .filter_map(|rest| rest.strip_suffix(';'))
        .map(|name| name.to_string())
        .collect()
}

/// The code of a file: each line up to its `//` comment (doc comments
/// included; a `//` inside a string literal is not looked for).
fn code(text: &str) -> String {
    text.lines()
        .map(|l| l.find("//").map_or(l, |i| &l[..i]))
        .collect::<Vec<_>>()
        .join("\n")
}

fn ident(s: &str) -> &str {
    let end = s
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    &s[..end]
}

/// The path segments right after each `prefix` in `code` (for
/// `prefix{a, b::c}`, each of a and b).
fn after(code: &str, prefix: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, _) in code.match_indices(prefix) {
        // not the tail of a longer path or name (`$crate::`, `a::crate::`)
        let before = code[..i].chars().next_back();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$' || c == ':') {
            continue;
        }
        let rest = code[i + prefix.len()..].trim_start();
        if let Some(group) = rest.strip_prefix('{') {
            // the top-level items of the group
            let mut depth = 0;
            let mut item_start = true;
            for (j, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => item_start = true,
                    c if c.is_whitespace() => {}
                    _ if item_start && depth == 0 => {
                        item_start = false;
                        let name = ident(&group[j..]);
                        if !name.is_empty() && name != "self" {
                            out.push(name.to_string());
                        }
                    }
                    _ => {}
                }
            }
        } else {
            let name = ident(rest);
            if !name.is_empty() {
                out.push(name.to_string());
            }
        }
    }
    out
}

/// The .rs files under `dir`, recursively.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display())) {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            out.extend(rust_files(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    out.sort();
    out
}

/// The units of src/, bottom-up, as lib.rs lists them.
fn units() -> Vec<String> {
    listed(&read(&src().join("lib.rs")), 0)
}

/// A unit's name (the folder, or the file at the top of src/) and, in a
/// folder, the file's module name.
fn unit_of(path: &Path) -> (String, Option<String>) {
    let rel = path.strip_prefix(src()).expect("under src/");
    let parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    match parts.as_slice() {
        [file] => (file.clone(), None),
        [folder, file] => (folder.clone(), Some(file.clone())),
        _ => panic!("{}: src/ has folders one level deep", rel.display()),
    }
}

fn position(list: &[String], name: &str) -> Option<usize> {
    list.iter().position(|n| n == name)
}

#[test]
fn lib_lists_every_unit_and_every_module_once() {
    let lib = read(&src().join("lib.rs"));
    let units = units();
    let want: BTreeSet<String> = declared(&lib).into_iter().collect();
    let got: BTreeSet<String> = units.iter().cloned().collect();
    assert_eq!(got, want, "lib.rs's list against its `pub mod`s");
    assert_eq!(got.len(), units.len(), "a unit listed twice in lib.rs");
    let mut on_disk = BTreeSet::new();
    for path in rust_files(&src()) {
        let (unit, file) = unit_of(&path);
        if unit != "lib" {
            on_disk.insert(unit.clone());
        }
        if let Some(f) = file.filter(|f| f != "mod") {
            on_disk.insert(format!("{unit}::{f}"));
        }
    }
    let mut want = got.clone();
    for folder in units.iter().filter(|u| src().join(u).is_dir()) {
        let m = read(&src().join(folder).join("mod.rs"));
        let modules = listed(&m, 0);
        let declared: BTreeSet<String> = declared(&m).into_iter().collect();
        assert_eq!(
            modules.iter().cloned().collect::<BTreeSet<_>>(),
            declared,
            "{folder}/mod.rs's list against its `pub mod`s"
        );
        // lib.rs repeats each folder's list, in the same order
        let in_lib: Vec<String> = listed(&lib, 2)
            .into_iter()
            .filter_map(|n| n.strip_prefix(&format!("{folder}::")).map(str::to_string))
            .collect();
        assert_eq!(
            in_lib, modules,
            "lib.rs's list of {folder}/ against {folder}/mod.rs"
        );
        want.extend(modules.iter().map(|m| format!("{folder}::{m}")));
    }
    assert_eq!(on_disk, want, "the files under src/ against the lists");
}

#[test]
fn every_module_opens_with_its_idea() {
    for path in rust_files(&src()) {
        let text = read(&path);
        let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
        assert!(
            first.starts_with("//! "),
            "{}: no //! line first",
            path.display()
        );
    }
}

/// Every `crate::x` path goes to x's own unit or one listed before it.
#[test]
fn units_use_only_the_units_below_them() {
    let units = units();
    let mut upward = Vec::new();
    for path in rust_files(&src()) {
        let (unit, _) = unit_of(&path);
        if unit == "lib" {
            continue;
        }
        let me =
            position(&units, &unit).unwrap_or_else(|| panic!("{unit} is not in lib.rs's list"));
        let file = path.strip_prefix(src()).expect("under src/").display();
        for used in after(&code(&read(&path)), "crate::") {
            match position(&units, &used) {
                Some(u) if u <= me => {}
                Some(_) => upward.push(format!("{file} uses crate::{used}")),
                None => upward.push(format!("{file}: crate::{used} is not a unit")),
            }
        }
    }
    assert!(
        upward.is_empty(),
        "upward or unknown paths:\n{}",
        upward.join("\n")
    );
}

/// Inside a folder, a file's paths to its siblings (`crate::folder::y`, or
/// `super::y` at the file's top) go to the files its mod.rs lists before it.
#[test]
fn files_use_only_the_files_below_them_in_their_folder() {
    let mut upward = Vec::new();
    for folder in units().iter().filter(|u| src().join(u).is_dir()) {
        let modules = listed(&read(&src().join(folder).join("mod.rs")), 0);
        for (me, file) in modules.iter().enumerate() {
            let path = src().join(folder).join(format!("{file}.rs"));
            let text = code(&read(&path));
            let mut used = after(&text, &format!("crate::{folder}::"));
            // `super::y` of a nested `mod tests` means this file's items;
            // a sibling's name there is still taken for the sibling
            used.extend(
                after(&text, "super::")
                    .into_iter()
                    .filter(|y| modules.contains(y)),
            );
            for y in used {
                match position(&modules, &y) {
                    Some(u) if u <= me => {}
                    Some(_) => upward.push(format!("{folder}/{file}.rs uses {folder}::{y}")),
                    None => {
                        upward.push(format!("{folder}/{file}.rs: {folder}::{y} is not a module"))
                    }
                }
            }
        }
    }
    assert!(
        upward.is_empty(),
        "upward or unknown paths:\n{}",
        upward.join("\n")
    );
}

/// The checks themselves: the path reader sees plain paths, groups and
/// macros, and not comments or longer paths.
#[test]
fn the_path_reader_reads_paths() {
    let text = code(
        "use crate::a::X;\nuse crate::{b::Y, c, self};\n// crate::d\n/// [`crate::e`]\n\
         crate::f::m!(x);\nlet v = $crate::g; let w = other::crate::h;\nuse crate::{\n    i::{J, K},\n    k,\n};",
    );
    assert_eq!(after(&text, "crate::"), ["a", "b", "c", "f", "i", "k"]);
    assert_eq!(
        listed("//! - [`a`]: x\n//!   - [`a::b`]: y\n//! - [`c`]", 0),
        ["a", "c"]
    );
    assert_eq!(listed("//! - [`a`]: x\n//!   - [`a::b`]: y\n", 2), ["a::b"]);
}

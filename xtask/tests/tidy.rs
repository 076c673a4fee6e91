//! The house rules ARCHITECTURE.md states, checked on the source text (in the manner of
//! rust-analyzer's tidy test): only the command line and the Python package print; no import
//! circle between the files of one crate; comments say why, not when (no session, turn or issue
//! numbers, dates or "no longer"); every library crate denies missing docs; no library crate
//! returns `Result<_, String>` (each has its error type, and reasons are typed).
//!
//! Each rule is a function of file texts, so that the tests at the bottom can show it failing
//! on a small broken tree as well as passing on the real one.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The crates that may print: the command line and the Python package.
const PRINTERS: [&str; 2] = ["nasch-figs", "nasch-py"];

/// The library crates, each of which must deny missing docs.
const LIBRARIES: [&str; 5] = [
    "nasch-core",
    "nasch-theory",
    "nasch-panels",
    "nasch-plot",
    "nasch-figs",
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Every `.rs` file under `dir`, by its path relative to `dir`, with its text.
fn sources(dir: &Path) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                todo.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p
                    .strip_prefix(dir)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                out.insert(rel, std::fs::read_to_string(&p).unwrap());
            }
        }
    }
    out
}

/// The crates of the workspace and the Python package, by name, with their `src/` files.
fn crates() -> BTreeMap<String, BTreeMap<String, String>> {
    let mut out = BTreeMap::new();
    for e in std::fs::read_dir(root().join("crates")).unwrap().flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        out.insert(name, sources(&e.path().join("src")));
    }
    out
}

/// A file's code before its unit tests (`#[cfg(test)]`), which may print and import freely.
fn before_tests(text: &str) -> &str {
    text.find("#[cfg(test)]").map_or(text, |i| &text[..i])
}

/// `file:line: what` for every printing macro or handle in a crate that may not print.
fn printing(krate: &str, files: &BTreeMap<String, String>) -> Vec<String> {
    if PRINTERS.contains(&krate) {
        return Vec::new();
    }
    const PRINTS: [&str; 7] = [
        "println!",
        "eprintln!",
        "print!",
        "eprint!",
        "dbg!",
        "stdout()",
        "stderr()",
    ];
    let mut out = Vec::new();
    for (path, text) in files {
        for (i, line) in before_tests(text).lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for p in PRINTS {
                let found = code.match_indices(p).any(|(at, _)| {
                    // `eprintln!` is not also a `println!`, nor `writeln!` a `print!`.
                    !code[..at].ends_with(|c: char| c.is_alphanumeric() || c == '_')
                });
                if found {
                    out.push(format!("{krate}/src/{path}:{}: {p}", i + 1));
                }
            }
        }
    }
    out
}

/// The words of history a comment must not hold, as a test of one comment's text.
fn history(comment: &str) -> Option<&'static str> {
    const MONTHS: [&str; 12] = [
        "January",
        "February",
        "March",
        "April",
        "May",
        "June",
        "July",
        "August",
        "September",
        "October",
        "November",
        "December",
    ];
    let lower = comment.to_lowercase();
    let numbered = |word: &str| {
        lower.match_indices(word).any(|(at, w)| {
            let starts_word = !lower[..at].ends_with(char::is_alphanumeric);
            let rest = lower[at + w.len()..].trim_start_matches([' ', '-', '#']);
            starts_word && rest.starts_with(|c: char| c.is_ascii_digit())
        })
    };
    if lower.contains("no longer") {
        return Some("\"no longer\"");
    }
    if numbered("session") || numbered("turn ") || numbered("issue") || numbered("round ") {
        return Some("a session, turn, round or issue number");
    }
    if lower.contains(" issue asks") || lower.contains("issue's choice") {
        return Some("an issue as the reason");
    }
    let words: Vec<&str> = comment.split_whitespace().collect();
    for w in words.windows(2) {
        let year = w[1].trim_matches(|c: char| !c.is_ascii_digit());
        if MONTHS.contains(&w[0]) && year.len() == 4 {
            return Some("a date");
        }
    }
    let bytes = comment.as_bytes();
    for (i, &b) in bytes.iter().enumerate() {
        // `#24` as an issue reference (not `#[`, `#!` or a colour `#ff0000`).
        if b == b'#'
            && bytes.get(i + 1).is_some_and(u8::is_ascii_digit)
            && !bytes[i + 1..].iter().take(6).all(u8::is_ascii_hexdigit)
        {
            return Some("an issue reference");
        }
    }
    None
}

/// `file:line: what` for every comment that tells history.
fn history_comments(krate: &str, files: &BTreeMap<String, String>) -> Vec<String> {
    let mut out = Vec::new();
    for (path, text) in files {
        for (i, line) in text.lines().enumerate() {
            let Some(at) = line.find("//") else { continue };
            if let Some(what) = history(&line[at..]) {
                out.push(format!("{krate}/src/{path}:{}: {what}", i + 1));
            }
        }
    }
    out
}

/// The module path of a source file (`config/mod.rs` → `config`, `lib.rs` → ``).
fn module_of(path: &str) -> Vec<String> {
    let p = path.trim_end_matches(".rs");
    let p = p.trim_end_matches("/mod");
    if p == "lib" || p == "main" {
        return Vec::new();
    }
    p.split('/').map(str::to_string).collect()
}

/// The file that defines module `module`, if the crate has one.
fn file_of(files: &BTreeMap<String, String>, module: &[String]) -> Option<String> {
    if module.is_empty() {
        return ["lib.rs", "main.rs"]
            .into_iter()
            .find(|f| files.contains_key(*f))
            .map(str::to_string);
    }
    let base = module.join("/");
    [format!("{base}.rs"), format!("{base}/mod.rs")]
        .into_iter()
        .find(|f| files.contains_key(f))
}

/// Every `use` path of `code`, braces expanded (`a::{b, c::d}` → `a::b`, `a::c::d`).
fn use_paths(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(at) = rest.find("use ") {
        let before = &rest[..at];
        let start_ok = before.is_empty() || before.ends_with(|c: char| c.is_whitespace());
        rest = &rest[at + 4..];
        let Some(end) = rest.find(';') else { break };
        if start_ok {
            expand("", &rest[..end], &mut out);
        }
        rest = &rest[end..];
    }
    out
}

fn expand(prefix: &str, tree: &str, out: &mut Vec<String>) {
    let tree: String = tree.chars().filter(|c| !c.is_whitespace()).collect();
    match tree.find('{') {
        None => out.push(format!("{prefix}{}", tree.split("as").next().unwrap_or(""))),
        Some(open) => {
            let head = &tree[..open];
            let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
            let mut depth = 0;
            let mut piece = String::new();
            for c in inner.chars().chain(std::iter::once(',')) {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    _ => {}
                }
                if c == ',' && depth == 0 {
                    if !piece.is_empty() {
                        expand(&format!("{prefix}{head}"), &piece, out);
                    }
                    piece.clear();
                } else {
                    piece.push(c);
                }
            }
        }
    }
}

/// `text` without its comments and string literals, whose words are not code.
fn code_only(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '/' if chars.peek() == Some(&'/') => {
                for c in chars.by_ref() {
                    if c == '\n' {
                        out.push('\n');
                        break;
                    }
                }
            }
            '"' => {
                while let Some(c) = chars.next() {
                    match c {
                        '\\' => {
                            chars.next();
                        }
                        '"' => break,
                        _ => {}
                    }
                }
                out.push_str("\"\"");
            }
            // A char literal such as '"' or '{' (not a lifetime: those have no closing quote).
            '\'' => {
                let rest: String = chars.clone().take(3).collect();
                let len = if rest.starts_with('\\') { 3 } else { 2 };
                if rest.chars().nth(len - 1) == Some('\'') {
                    for _ in 0..len {
                        chars.next();
                    }
                    out.push_str("' '");
                } else {
                    out.push(c);
                }
            }
            _ => out.push(c),
        }
    }
    out
}

/// Paths written inline in code (`crate::config::Panel` in an expression).
fn inline_paths(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let starts = code
        .match_indices("crate::")
        .chain(code.match_indices("super::"))
        .filter(|&(at, _)| {
            !code[..at].ends_with(|c: char| c.is_alphanumeric() || c == '_' || c == ':')
        });
    for (at, _) in starts {
        let path: String = code[at..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':')
            .collect();
        // `crate::checks::{…}` of a `use` is read there, brace by brace.
        if !path.ends_with("::") {
            out.push(path);
        }
    }
    out
}

/// The names a face file (`lib.rs`, `mod.rs`) re-exports, each with the module path it comes
/// from (`pub use peaks::{find_peaks}` in `checks/mod.rs` → `find_peaks` from `checks::peaks`).
fn re_exports(files: &BTreeMap<String, String>, face: &str) -> BTreeMap<String, Vec<String>> {
    let module = module_of(face);
    let mut out = BTreeMap::new();
    let text = before_tests(&files[face]);
    for line in text.split(';') {
        let Some(at) = line.find("pub use ") else {
            continue;
        };
        let mut paths = Vec::new();
        expand("", &line[at + 8..], &mut paths);
        for p in paths {
            if let Some(target) = absolute(&module, &p) {
                if let Some(name) = target.last() {
                    out.insert(name.clone(), target[..target.len() - 1].to_vec());
                }
            }
        }
    }
    out
}

/// A path as seen from module `module`, made absolute within the crate (`None`: another crate).
fn absolute(module: &[String], path: &str) -> Option<Vec<String>> {
    let parts: Vec<&str> = path.split("::").filter(|s| !s.is_empty()).collect();
    let (mut base, rest): (Vec<String>, &[&str]) = match parts.first() {
        Some(&"crate") => (Vec::new(), &parts[1..]),
        Some(&"super") | Some(&"self") => (module.to_vec(), &parts[..]),
        // `use peaks::x` inside a module names its child `peaks`.
        Some(_) if !module.is_empty() || parts.len() > 1 => (module.to_vec(), &parts[..]),
        _ => return None,
    };
    let mut rest = rest;
    while let Some(&first) = rest.first() {
        match first {
            "super" => {
                base.pop();
            }
            "self" => {}
            _ => break,
        }
        rest = &rest[1..];
    }
    base.extend(rest.iter().map(|s| s.to_string()));
    Some(base)
}

/// The file `path` (absolute within the crate) comes from, following the re-exports of face
/// files to the file that defines the name.
fn resolve(files: &BTreeMap<String, String>, path: &[String]) -> Option<String> {
    let mut path = path.to_vec();
    for _ in 0..8 {
        let (file, at) = (0..=path.len())
            .rev()
            .find_map(|n| file_of(files, &path[..n]).map(|f| (f, n)))?;
        let is_face = file.ends_with("mod.rs") || file == "lib.rs";
        let Some(name) = path.get(at).filter(|_| is_face) else {
            return Some(file);
        };
        match re_exports(files, &file).get(name) {
            Some(from) if from.as_slice() != &path[..at] => {
                path = from
                    .iter()
                    .cloned()
                    .chain(path[at..].iter().cloned())
                    .collect();
            }
            _ => return Some(file),
        }
    }
    None
}

/// The import graph between a crate's files: for each file, the files it takes names from.
fn imports(files: &BTreeMap<String, String>) -> BTreeMap<String, BTreeSet<String>> {
    let mut graph = BTreeMap::new();
    for (path, text) in files {
        let module = module_of(path);
        // A `mod.rs` or `lib.rs` names its children to declare them: that is not an import.
        let code = code_only(before_tests(text));
        let code = code.as_str();
        let mut targets = BTreeSet::new();
        let uses = use_paths(code);
        let inline = inline_paths(code);
        for p in uses.iter().chain(&inline) {
            let Some(abs) = absolute(&module, p) else {
                continue;
            };
            let Some(file) = resolve(files, &abs).filter(|f| f != path) else {
                continue;
            };
            // A module's children may use what its face (`mod.rs`, `lib.rs`) defines: the
            // face is the module itself, and it lists them.
            let face_of_ancestor = (file.ends_with("mod.rs") || file == "lib.rs")
                && module.starts_with(&module_of(&file));
            if !face_of_ancestor {
                targets.insert(file);
            }
        }
        // A face's own `pub use` lines are how it shows its children, not imports of them.
        if path.ends_with("mod.rs") || path == "lib.rs" {
            let shown: BTreeSet<String> = re_exports(files, path)
                .values()
                .filter_map(|m| file_of(files, m))
                .collect();
            targets.retain(|t| !shown.contains(t) || uses_privately(code, t));
        }
        graph.insert(path.clone(), targets);
    }
    graph
}

/// Whether a face file imports from `child` with a private `use` (beside re-exporting it).
fn uses_privately(code: &str, child: &str) -> bool {
    let stem = child
        .trim_end_matches(".rs")
        .trim_end_matches("/mod")
        .rsplit('/')
        .next()
        .unwrap_or("");
    code.split(';')
        .filter(|s| !s.contains("pub use") && !s.contains("pub(crate) use"))
        .any(|s| s.contains(&format!("use {stem}::")) || s.contains(&format!("{stem}::")))
}

/// The import circles of a graph, each as its files in order.
fn circles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    let mut out: Vec<Vec<String>> = Vec::new();
    for start in graph.keys() {
        // Shortest way back to `start` (breadth first), so each circle is found small.
        let mut seen: BTreeMap<&String, &String> = BTreeMap::new();
        let mut frontier = vec![start];
        let mut found = None;
        'search: while !frontier.is_empty() {
            let mut next = Vec::new();
            for f in frontier {
                for t in graph.get(f).into_iter().flatten() {
                    if t == start {
                        found = Some(f);
                        break 'search;
                    }
                    if !seen.contains_key(t) {
                        seen.insert(t, f);
                        next.push(t);
                    }
                }
            }
            frontier = next;
        }
        let Some(mut at) = found else { continue };
        let mut circle = vec![at.clone()];
        while at != start {
            at = seen[at];
            circle.push(at.clone());
        }
        circle.reverse();
        let mut key = circle.clone();
        key.sort();
        if !out.iter().any(|c| {
            let mut k = c.clone();
            k.sort();
            k == key
        }) {
            out.push(circle);
        }
    }
    out
}

fn import_circles(krate: &str, files: &BTreeMap<String, String>) -> Vec<String> {
    circles(&imports(files))
        .into_iter()
        .map(|c| format!("{krate}: {} -> {}", c.join(" -> "), c[0]))
        .collect()
}

fn denies_missing_docs(krate: &str, files: &BTreeMap<String, String>) -> Vec<String> {
    let lib = files.get("lib.rs").map_or("", String::as_str);
    if LIBRARIES.contains(&krate) && !lib.contains("#![deny(missing_docs)]") {
        return vec![format!("{krate}/src/lib.rs: no #![deny(missing_docs)]")];
    }
    Vec::new()
}

/// Where a library's code (its tests aside) has a `Result` whose error is a bare `String`.
fn string_errors(krate: &str, files: &BTreeMap<String, String>) -> Vec<String> {
    if !LIBRARIES.contains(&krate) {
        return Vec::new();
    }
    let mut found = Vec::new();
    for (path, text) in files {
        for (k, line) in code_only(before_tests(text)).lines().enumerate() {
            let squeezed: String = line.chars().filter(|c| !c.is_whitespace()).collect();
            if squeezed.contains("Result<") && squeezed.contains(",String>") {
                found.push(format!("{krate}/src/{path}:{}: {}", k + 1, line.trim()));
            }
        }
    }
    found
}

type Rule = fn(&str, &BTreeMap<String, String>) -> Vec<String>;

const RULES: [(&str, Rule); 5] = [
    ("prints outside nasch-figs and nasch-py", printing),
    ("import circle between files", import_circles),
    ("history in a comment", history_comments),
    ("public items may go undocumented", denies_missing_docs),
    ("Result<_, String> in a library", string_errors),
];

#[test]
fn the_house_rules_hold() {
    let mut broken = Vec::new();
    for (krate, files) in crates() {
        for (rule, check) in RULES {
            broken.extend(
                check(&krate, &files)
                    .into_iter()
                    .map(|b| format!("{rule}: {b}")),
            );
        }
    }
    assert!(broken.is_empty(), "\n{}", broken.join("\n"));
}

/// A small crate, file by file.
fn tree(files: &[(&str, &str)]) -> BTreeMap<String, String> {
    files
        .iter()
        .map(|(p, t)| (p.to_string(), t.to_string()))
        .collect()
}

#[test]
fn each_rule_fails_on_a_tree_that_breaks_it() {
    let prints = tree(&[("lib.rs", "pub fn f() { println!(\"x\"); }\n")]);
    assert_eq!(printing("nasch-panels", &prints).len(), 1);
    assert!(printing("nasch-figs", &prints).is_empty());
    let quiet = tree(&[("lib.rs", "pub fn f() { writeln!(s, \"x\").ok(); }\n")]);
    assert!(printing("nasch-panels", &quiet).is_empty());

    let circle = tree(&[
        ("lib.rs", "pub mod a;\npub mod b;\npub mod c;\n"),
        ("a.rs", "use crate::b::B;\npub struct A;\n"),
        ("b.rs", "use crate::c::C;\npub struct B;\n"),
        ("c.rs", "pub struct C(crate::a::A);\n"),
    ]);
    let found = import_circles("x", &circle);
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(
        found[0].contains("a.rs") && found[0].contains("c.rs"),
        "{found:?}"
    );
    // Through a face's re-export: `checks::find` is `checks/peaks.rs`'s.
    let through_face = tree(&[
        ("lib.rs", "pub mod checks;\npub mod runner;\n"),
        ("checks/mod.rs", "pub mod peaks;\npub use peaks::find;\n"),
        (
            "checks/peaks.rs",
            "use crate::runner::R;\npub fn find() {}\n",
        ),
        ("runner.rs", "use crate::checks::find;\npub struct R;\n"),
    ]);
    assert_eq!(import_circles("x", &through_face).len(), 1);
    let one_way = tree(&[
        ("lib.rs", "pub mod a;\npub mod b;\n"),
        ("a.rs", "use crate::b::B;\n"),
        ("b.rs", "pub struct B;\n"),
    ]);
    assert!(import_circles("x", &one_way).is_empty());

    for told in [
        "// fixed in session 3",
        "// (#24) the open road",
        "// measured in December 2026",
        "// the ring no longer wraps",
        "// as issue 12 asked",
    ] {
        let t = tree(&[("lib.rs", told)]);
        assert_eq!(history_comments("x", &t).len(), 1, "{told}");
    }
    for why in [
        "// Chowdhury et al. (1997), Eq. 12",
        "// colour #1f77b4",
        "// 2 sessions of a cluster",
        "// c around 0.3",
    ] {
        let t = tree(&[("lib.rs", why)]);
        assert!(history_comments("x", &t).is_empty(), "{why}");
    }

    let undocumented = tree(&[("lib.rs", "//! A crate.\npub fn f() {}\n")]);
    assert_eq!(denies_missing_docs("nasch-core", &undocumented).len(), 1);

    let stringly = tree(&[(
        "lib.rs",
        "pub fn f() -> Result<Vec<u8>, String> { todo!() }\n",
    )]);
    assert_eq!(string_errors("nasch-panels", &stringly).len(), 1);
    assert!(string_errors("nasch-py", &stringly).is_empty());
    let typed = tree(&[(
        "lib.rs",
        "pub fn f() -> Result<String, Error> { todo!() }\n",
    )]);
    assert!(string_errors("nasch-panels", &typed).is_empty());
}

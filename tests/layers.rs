//! The layering of `src/`, as ARCHITECTURE.md draws it: its table "Layers" lists each
//! top-level module with the modules it may use. This test reads that table and every source
//! file, and fails when a module uses one it may not (an upward or sideways import), when the
//! table has a cycle, or when a module is missing from it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

type Graph = BTreeMap<String, BTreeSet<String>>;

/// The table's rows: `| `module` | `a`, `b` |` (`—` for none), between the heading
/// "## Layers" and the next heading.
fn allowed() -> Graph {
    let mut out = Graph::new();
    for line in rows() {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let name = cells[1].trim_matches('`').to_owned();
        let uses = cells[2]
            .split(',')
            .map(|c| c.trim().trim_matches('`').to_owned())
            .filter(|c| !c.is_empty() && c != "—")
            .collect();
        assert!(
            out.insert(name.clone(), uses).is_none(),
            "{name} listed twice"
        );
    }
    assert!(out.len() > 5, "the table was not found: {out:?}");
    out
}

/// The rows of the section "## Layers" of ARCHITECTURE.md, in order.
fn rows() -> Vec<String> {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/ARCHITECTURE.md"))
        .expect("ARCHITECTURE.md");
    let section = text
        .split("\n## ")
        .find(|s| s.starts_with("Layers"))
        .expect("ARCHITECTURE.md has a section \"## Layers\"");
    section
        .lines()
        .filter(|l| l.starts_with("| `"))
        .map(str::to_owned)
        .collect()
}

/// Every `crate::<module>` a top-level module's code names (comments skipped).
fn used() -> Graph {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = Graph::new();
    let mut files = vec![src.clone()];
    while let Some(dir) = files.pop() {
        for entry in std::fs::read_dir(&dir).expect("src/ reads") {
            let path = entry.expect("an entry").path();
            if path.is_dir() {
                files.push(path);
                continue;
            }
            if path.extension().is_none_or(|x| x != "rs") {
                continue;
            }
            let rel = path.strip_prefix(&src).unwrap();
            let first = rel
                .components()
                .next()
                .unwrap()
                .as_os_str()
                .to_string_lossy();
            let module = first.trim_end_matches(".rs").to_owned();
            if module == "lib" || module == "cli" {
                continue; // the crate root and the CLI, above every layer
            }
            let uses = out.entry(module.clone()).or_default();
            let text = std::fs::read_to_string(&path).unwrap();
            for line in text.lines() {
                let code = line.split("//").next().unwrap_or("");
                for (at, _) in code.match_indices("crate::") {
                    let name: String = code[at + 7..]
                        .chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect();
                    if name != module && !name.is_empty() {
                        uses.insert(name);
                    }
                }
            }
        }
    }
    out
}

#[test]
fn no_module_uses_a_layer_it_may_not() {
    let allowed = allowed();
    let used = used();
    let mut wrong = Vec::new();
    for (module, uses) in &used {
        let Some(may) = allowed.get(module) else {
            wrong.push(format!("src/{module} is not in ARCHITECTURE.md's table"));
            continue;
        };
        for u in uses.difference(may) {
            wrong.push(format!(
                "{module} uses {u}, which the table does not allow it"
            ));
        }
    }
    for module in allowed.keys() {
        if !used.contains_key(module) {
            wrong.push(format!(
                "the table lists {module}, which src/ does not have"
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn the_layers_have_no_cycle_and_are_listed_bottom_up() {
    // Each row may use only rows above it in the table, so the table is an order with no
    // cycle, read from the foundation up.
    let allowed = allowed();
    let rows = rows();
    let order: Vec<&str> = rows
        .iter()
        .map(|line| line.split('|').nth(1).unwrap().trim().trim_matches('`'))
        .collect();
    for (i, module) in order.iter().enumerate() {
        for u in &allowed[*module] {
            let at = order.iter().position(|m| m == u);
            assert!(
                at.is_some_and(|at| at < i),
                "{module} may use {u}, which is not listed above it"
            );
        }
    }
}

#[test]
fn the_check_sees_an_upward_import() {
    // The reader finds what it must: the renderer's use of the GPU foundation, the
    // session's of the scene.
    let used = used();
    assert!(used["render"].contains("gpu") && used["session"].contains("scene"));
    assert!(
        !used["sim"].contains("model"),
        "sim uses glam and math only"
    );
}

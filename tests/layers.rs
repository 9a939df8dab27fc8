//! Rules of the source tree. The layering of the library's top-level modules: which modules reach
//! which through `crate::` paths, and the cycles among them; a new cycle fails (the known list is
//! empty and only shrinks). The printed graph (`cargo test --test layers -- --nocapture`) is the
//! module map of the crate. And determinism: no library file calls the platform's libm (the std
//! float methods `sin`, `exp`, ...); everything goes through `src/math.rs`.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// Strongly connected groups of top-level modules that still reach each other (to be untangled:
/// each is an upward edge from a lower floor). Sorted names, one group per entry.
const KNOWN_CYCLES: &[&[&str]] = &[];

fn rust_files(path: &Path, out: &mut Vec<PathBuf>) {
    if path.is_dir() {
        let mut entries: Vec<_> = fs::read_dir(path)
            .expect("readable src dir")
            .map(|e| e.expect("dir entry").path())
            .collect();
        entries.sort();
        for p in entries {
            rust_files(&p, out);
        }
    } else if path.extension().is_some_and(|e| e == "rs") {
        out.push(path.to_path_buf());
    }
}

/// Top-level module name -> the other top-level modules its files name as `crate::<module>`.
fn module_graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut tops = BTreeMap::new();
    for e in fs::read_dir(&src).expect("src/") {
        let p = e.expect("entry").path();
        let name = p.file_stem().unwrap().to_string_lossy().to_string();
        if name == "lib" || name == "bin" || name == "main" {
            continue;
        }
        tops.insert(name, p);
    }
    let mut graph = BTreeMap::new();
    for (name, path) in &tops {
        let mut files = Vec::new();
        rust_files(path, &mut files);
        let mut deps = BTreeSet::new();
        for f in files {
            let text = fs::read_to_string(&f).expect("readable source");
            for (i, _) in text.match_indices("crate::") {
                let rest = &text[i + "crate::".len()..];
                let ident: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if ident != *name && tops.contains_key(&ident) {
                    deps.insert(ident);
                }
            }
        }
        graph.insert(name.clone(), deps);
    }
    graph
}

/// The strongly connected components with more than one module (Tarjan's algorithm).
fn cycles(graph: &BTreeMap<String, BTreeSet<String>>) -> BTreeSet<Vec<String>> {
    struct State<'a> {
        graph: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on_stack: BTreeSet<&'a str>,
        next: usize,
        out: BTreeSet<Vec<String>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a str) {
        s.index.insert(v, s.next);
        s.low.insert(v, s.next);
        s.next += 1;
        s.stack.push(v);
        s.on_stack.insert(v);
        for w in &s.graph[v] {
            let w = w.as_str();
            if !s.index.contains_key(w) {
                visit(s, w);
                let lw = s.low[w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if s.on_stack.contains(w) {
                let iw = s.index[w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if s.low[v] == s.index[v] {
            let mut group = Vec::new();
            loop {
                let w = s.stack.pop().unwrap();
                s.on_stack.remove(w);
                group.push(w.to_string());
                if w == v {
                    break;
                }
            }
            if group.len() > 1 {
                group.sort();
                s.out.insert(group);
            }
        }
    }
    let mut s = State {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        next: 0,
        out: BTreeSet::new(),
    };
    for v in graph.keys() {
        if !s.index.contains_key(v.as_str()) {
            visit(&mut s, v.as_str());
        }
    }
    s.out
}

#[test]
fn no_new_cycle_between_top_level_modules() {
    let graph = module_graph();
    for (m, deps) in &graph {
        println!(
            "{m} -> {}",
            deps.iter().cloned().collect::<Vec<_>>().join(", ")
        );
    }
    let found = cycles(&graph);
    let known: BTreeSet<Vec<String>> = KNOWN_CYCLES
        .iter()
        .map(|g| g.iter().map(|s| s.to_string()).collect())
        .collect();
    let new: Vec<_> = found.difference(&known).collect();
    let gone: Vec<_> = known.difference(&found).collect();
    assert!(
        new.is_empty(),
        "new cycles between top-level modules: {new:?} (a lower module must not name a higher one)"
    );
    assert!(
        gone.is_empty(),
        "these cycles are gone: take them out of KNOWN_CYCLES in tests/layers.rs: {gone:?}"
    );
}

#[test]
fn the_cycle_finder_sees_a_cycle_and_a_chain() {
    let g = |edges: &[(&str, &str)]| {
        let mut m: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for (a, b) in edges {
            m.entry(a.to_string()).or_default().insert(b.to_string());
            m.entry(b.to_string()).or_default();
        }
        m
    };
    assert!(cycles(&g(&[("a", "b"), ("b", "c")])).is_empty());
    let c = cycles(&g(&[("a", "b"), ("b", "c"), ("c", "a"), ("c", "d")]));
    assert_eq!(
        c.into_iter().collect::<Vec<_>>(),
        vec![vec!["a".to_string(), "b".into(), "c".into()]]
    );
}

/// The std float methods that would call the platform's libm (glibc natively, a musl port in WASM),
/// which may differ in the last bit; the library calls `crate::math` instead (`x.dsin()` etc.).
const PLATFORM_LIBM: &[&str] = &[
    "sin", "cos", "tan", "sin_cos", "asin", "acos", "atan", "atan2", "hypot", "powf", "exp",
    "exp2", "exp_m1", "ln", "ln_1p", "log10", "log2", "tanh", "sinh", "cosh", "cbrt",
];

/// The calls of `PLATFORM_LIBM` methods in `text` (`.name(` or `f64::name(`), as `line: code`.
fn platform_libm_calls(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        for name in PLATFORM_LIBM {
            for prefix in [".", "f64::", "f32::"] {
                let pat = format!("{prefix}{name}(");
                if code.match_indices(&pat).any(|(i, _)| {
                    // `.sin(` but not `.dsin(` or `math::sin(`
                    prefix != "." || !code[..i].ends_with("math:")
                }) {
                    out.push(format!("{}: {}", n + 1, line.trim()));
                }
            }
        }
    }
    out
}

#[test]
fn the_library_takes_every_elementary_function_from_crate_math() {
    let mut files = Vec::new();
    rust_files(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        &mut files,
    );
    let mut found = Vec::new();
    for f in files {
        let rel = f
            .strip_prefix(env!("CARGO_MANIFEST_DIR"))
            .unwrap()
            .display()
            .to_string();
        if rel.ends_with("src/math.rs") || rel.contains("src/bin/") {
            continue; // math.rs is where they live (its tests compare with std); the CLI computes none
        }
        let text = fs::read_to_string(&f).expect("readable source");
        found.extend(
            platform_libm_calls(&text)
                .into_iter()
                .map(|c| format!("{rel}:{c}")),
        );
    }
    assert!(
        found.is_empty(),
        "platform libm calls (use crate::math, e.g. x.dsin()): {found:#?}"
    );
}

#[test]
fn the_libm_scan_sees_a_call_and_passes_the_replacements() {
    assert_eq!(platform_libm_calls("let s = a.sin();").len(), 1);
    assert_eq!(platform_libm_calls("let s = f64::atan2(y, x);").len(), 1);
    assert!(
        platform_libm_calls("let s = a.dsin() + y.datan2(x) + math::exp(z); // a.sin()").is_empty()
    );
}

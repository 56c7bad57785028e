//! The workspace stays easy to enter: ARCHITECTURE.md lists every source file and no file
//! it lists is gone, no source file (Rust, the page's JavaScript, Python) grows past 600
//! lines, and nothing cites a document the repository does not hold (a path outside it,
//! or a tracker's issue number).

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// Files under `dir` whose names end in one of `ends`, skipping build output and hidden
/// folders but CI's.
fn files(dir: &Path, ends: &[&str], out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if (name.starts_with('.') && name != ".ci") || name == "target" {
            continue;
        }
        if path.is_dir() {
            files(&path, ends, out);
        } else if ends.iter().any(|e| name.ends_with(e)) {
            out.push(path);
        }
    }
}

fn relative(path: &Path) -> String {
    path.strip_prefix(root()).unwrap().display().to_string()
}

#[test]
fn architecture_lists_every_source_file_and_no_missing_one() {
    let architecture = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let mut sources = Vec::new();
    files(&root(), &[".rs"], &mut sources);
    let unlisted: Vec<String> = sources
        .iter()
        .map(|p| relative(p))
        .filter(|p| !architecture.contains(&format!("- `{p}`:")))
        .collect();
    assert!(unlisted.is_empty(), "not in ARCHITECTURE.md: {unlisted:#?}");
    let missing: Vec<&str> = architecture
        .lines()
        .filter_map(|l| l.strip_prefix("- `")?.split_once("`:").map(|(p, _)| p))
        .filter(|p| p.ends_with(".rs") && !root().join(p).is_file())
        .collect();
    assert!(missing.is_empty(), "listed but gone: {missing:?}");
}

#[test]
fn no_source_file_is_over_600_lines() {
    let mut sources = Vec::new();
    files(&root(), &[".rs", ".js", ".py"], &mut sources);
    let long: Vec<(String, usize)> = sources
        .iter()
        .map(|p| {
            (
                relative(p),
                std::fs::read_to_string(p).unwrap().lines().count(),
            )
        })
        .filter(|(_, n)| *n > 600)
        .collect();
    assert!(long.is_empty(), "split these by job: {long:?}");
}

#[test]
fn nothing_cites_a_document_outside_the_repository() {
    let mut texts = Vec::new();
    let kinds = [
        ".rs", ".md", ".toml", ".json", ".sh", ".py", ".js", ".html", "run",
    ];
    files(&root(), &kinds, &mut texts);
    // Built from parts, so that this file is no citation itself.
    let outside = [
        format!("{}/{}", "..", "shared"),
        format!("{}/{}", "shared", "design"),
    ];
    let mut found = Vec::new();
    for path in &texts {
        let Ok(text) = std::fs::read_to_string(path) else {
            continue;
        };
        for (n, line) in text.lines().enumerate() {
            let lower = line.to_lowercase();
            let cites_issue = lower.match_indices(concat!("issue", " ")).any(|(i, m)| {
                let rest = &lower[i + m.len()..];
                rest.trim_start_matches('#')
                    .starts_with(|c: char| c.is_ascii_digit())
            });
            if cites_issue || outside.iter().any(|o| line.contains(o.as_str())) {
                found.push(format!("{}:{}: {}", relative(path), n + 1, line.trim()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "cites what a clone does not hold: {found:#?}"
    );
}

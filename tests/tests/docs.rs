//! Checks of the documentation against the repository: the paths ARCHITECTURE.md names exist,
//! the README stays a front door (short, no issue numbers), every embedded figure and linked
//! page exists, and the README's test command is the one `.ci/run` runs.
//!
//! The expectations are the repository itself (files on disk, `.ci/run`), not anything the
//! documentation says about itself.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

/// The workspace root (this crate lives in `tests/`).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

fn read(rel: &str) -> String {
    let path = root().join(rel);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The Markdown files of the front door and of `docs/`, as (path relative to the root, text).
fn markdown_files() -> Vec<(String, String)> {
    let mut files = vec![("README.md".to_string(), read("README.md"))];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .expect("docs/ exists")
        .map(|e| e.expect("readable docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    docs.sort();
    assert!(!docs.is_empty(), "docs/ holds no .md file");
    for p in docs {
        let rel = format!("docs/{}", p.file_name().unwrap().to_string_lossy());
        let text = read(&rel);
        files.push((rel, text));
    }
    files
}

/// The lines of `text` outside fenced code blocks, with their 1-based numbers.
fn prose_lines(text: &str) -> Vec<(usize, &str)> {
    let mut fenced = false;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if !fenced {
            out.push((i + 1, line));
        }
    }
    out
}

/// The contents of every `inline code` span of the prose, with the line it starts on (a span
/// may continue on the next line).
fn code_spans(text: &str) -> Vec<(usize, String)> {
    let lines = prose_lines(text);
    let joined: Vec<&str> = lines.iter().map(|&(_, l)| l).collect();
    let joined = joined.join("\n");
    let mut out = Vec::new();
    let mut offset = 0;
    for (k, piece) in joined.split('`').enumerate() {
        if k % 2 == 1 {
            let row = joined[..offset].matches('\n').count();
            out.push((lines[row].0, piece.replace('\n', " ")));
        }
        offset += piece.len() + 1;
    }
    out
}

/// Whether a code span names a repository path: no whitespace, and a `/` or a known extension.
fn names_path(span: &str) -> bool {
    !span.is_empty()
        && !span.contains(char::is_whitespace)
        && !span.contains("::")
        && !span.starts_with('-')
        && (span.contains('/')
            || span.ends_with(".rs")
            || span.ends_with(".md")
            || span.ends_with(".toml"))
}

/// The part of a path that must exist: up to the last `/` before a placeholder
/// (`<name>`, `*`, `{a,b}`, `…`), or the whole path.
fn concrete_prefix(path: &str) -> &str {
    match path.find(['<', '*', '{', '…']) {
        Some(i) => path[..i].rfind('/').map_or("", |j| &path[..=j]),
        None => path,
    }
}

/// Occurrences of "issue" followed by a number (`issue 10`, `Issue #7`, `issues 9`).
fn issue_numbers(text: &str) -> Vec<String> {
    let lower = text.to_lowercase();
    let mut found = Vec::new();
    for (i, _) in lower.match_indices("issue") {
        let rest = lower[i + "issue".len()..].trim_start_matches('s');
        let rest = rest.trim_start_matches([' ', '#']);
        if rest.starts_with(|c: char| c.is_ascii_digit()) {
            found.push(lower[i..].chars().take(20).collect());
        }
    }
    found
}

#[test]
fn architecture_names_only_existing_paths() {
    let text = read("ARCHITECTURE.md");
    let mut checked = 0;
    let mut missing = Vec::new();
    for (line, span) in code_spans(&text) {
        if !names_path(&span) {
            continue;
        }
        let path = concrete_prefix(&span);
        if path.is_empty() {
            continue;
        }
        checked += 1;
        if !root().join(path).exists() {
            missing.push(format!("ARCHITECTURE.md:{line}: `{span}`"));
        }
    }
    // The document is about the layout: a handful of paths would mean the parser broke.
    assert!(
        checked >= 30,
        "only {checked} paths found in ARCHITECTURE.md"
    );
    assert!(
        missing.is_empty(),
        "paths named in ARCHITECTURE.md that do not exist:\n{}",
        missing.join("\n")
    );
}

#[test]
fn readme_is_short_and_free_of_issue_numbers() {
    let readme = read("README.md");
    let lines = readme.lines().count();
    assert!(lines < 260, "README.md has {lines} lines (limit 259)");
    for (file, text) in markdown_files() {
        for (n, line) in prose_lines(&text) {
            if line.starts_with('#') {
                assert!(
                    issue_numbers(line).is_empty(),
                    "{file}:{n}: heading with an issue number: {line}"
                );
            }
        }
        let found = issue_numbers(&text);
        assert!(
            found.is_empty(),
            "{file}: issue numbers in the text: {found:?}"
        );
    }
}

/// Targets of Markdown images `![alt](target)`, links `[text](target)` and `<img src="target">`.
fn link_targets(text: &str) -> Vec<(usize, bool, String)> {
    let mut out = Vec::new();
    for (n, line) in prose_lines(text) {
        for (i, _) in line.match_indices("](") {
            let rest = &line[i + 2..];
            let Some(end) = rest.find(')') else { continue };
            let target = rest[..end].split_whitespace().next().unwrap_or("");
            let image = line[..i]
                .rfind('[')
                .is_some_and(|open| line[..open].ends_with('!'));
            out.push((n, image, target.to_string()));
        }
        for (i, _) in line.match_indices("<img src=\"") {
            let rest = &line[i + "<img src=\"".len()..];
            if let Some(end) = rest.find('"') {
                out.push((n, true, rest[..end].to_string()));
            }
        }
    }
    out
}

#[test]
fn embedded_figures_and_linked_pages_exist() {
    let mut readme_figures = 0;
    for (file, text) in markdown_files() {
        let dir = Path::new(&file).parent().unwrap_or(Path::new(""));
        for (n, image, target) in link_targets(&text) {
            if target.starts_with("http://") || target.starts_with("https://") {
                continue;
            }
            let local = target.split('#').next().unwrap_or("");
            if local.is_empty() {
                continue;
            }
            let path = root().join(dir).join(local);
            assert!(
                path.exists(),
                "{file}:{n}: {} {target} does not exist",
                if image { "figure" } else { "link" }
            );
            if image {
                let svg = std::fs::read_to_string(&path).unwrap_or_default();
                assert!(
                    !local.ends_with(".svg") || svg.contains("<svg"),
                    "{file}:{n}: {target} is not an SVG file"
                );
                if file == "README.md" {
                    readme_figures += 1;
                }
            }
        }
    }
    assert!(
        readme_figures >= 2,
        "the README embeds {readme_figures} figures, want the Bode plot and the locus"
    );
}

#[test]
fn readme_gives_the_test_command_ci_runs() {
    let ci = read(".ci/run");
    let lines: Vec<&str> = ci
        .lines()
        .map(str::trim)
        .filter(|l| !l.starts_with('#') && l.starts_with("cargo test"))
        .collect();
    // One run of the tests; a build beforehand (`--no-run`, while the clients install) must be
    // the same command, so that the run compiles nothing more.
    let (builds, commands): (Vec<&str>, Vec<&str>) =
        lines.iter().partition(|l| l.ends_with(" --no-run"));
    assert_eq!(
        commands.len(),
        1,
        ".ci/run: want one `cargo test` line that runs the tests, got {commands:?}"
    );
    let command = commands[0];
    assert_eq!(command, "cargo test --workspace");
    for build in builds {
        assert_eq!(
            build,
            format!("{command} --no-run"),
            ".ci/run builds another set"
        );
    }
    let readme = read("README.md");
    let in_code = readme.lines().any(|l| {
        l.trim() == command
            || l.trim().starts_with(&format!("{command} "))
            || l.contains(&format!("`{command}`"))
    });
    assert!(
        in_code,
        "README.md does not give the test command `{command}`"
    );
}

//! The documentation's structure: the guide's table of contents lists
//! every chapter, and every relative link of the README, ARCHITECTURE.md
//! and the guide leads to a file that exists (the commands they show are
//! run by `.ci/docs-commands`).

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `text` with its code spans (`` `…` ``) and fenced blocks blanked:
/// `ms[j, k](t, n)` there is code, not a link.
fn without_code(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut fenced = false;
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            out.push('\n');
            continue;
        }
        if !fenced {
            // every other backtick-delimited stretch is code
            for (i, part) in line.split('`').enumerate() {
                if i % 2 == 0 {
                    out.push_str(part);
                }
            }
        }
        out.push('\n');
    }
    out
}

/// The targets of the Markdown links `[text](target)` of `text` outside
/// code, without anchors, web addresses or e-mail addresses.
fn links(text: &str) -> Vec<String> {
    let text = without_code(text);
    let mut out = Vec::new();
    let mut rest = text.as_str();
    while let Some(i) = rest.find("](") {
        rest = &rest[i + 2..];
        let Some(end) = rest.find(')') else { break };
        let target = rest[..end].split('#').next().unwrap_or("").trim();
        if !target.is_empty() && !target.contains("://") && !target.starts_with("mailto:") {
            out.push(target.to_string());
        }
        rest = &rest[end..];
    }
    out
}

fn chapters() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(root().join("docs/guide"))
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    v.retain(|p| p.extension().is_some_and(|e| e == "md") && p.file_name().is_some_and(|n| n != "README.md"));
    v.sort();
    v
}

#[test]
fn the_guide_lists_every_chapter() {
    let toc = std::fs::read_to_string(root().join("docs/guide/README.md")).unwrap_or_default();
    let listed = links(&toc);
    let chapters = chapters();
    assert!(chapters.len() >= 8, "{chapters:?}");
    for c in &chapters {
        let name = c.file_name().and_then(|n| n.to_str()).unwrap_or("");
        assert!(listed.iter().any(|l| l == name), "docs/guide/README.md does not list {name}");
    }
    for l in &listed {
        assert!(root().join("docs/guide").join(l).is_file(), "the contents list {l}, which is not a chapter");
    }
}

#[test]
fn every_relative_link_leads_to_a_file() {
    let mut docs = vec![root().join("README.md"), root().join("ARCHITECTURE.md"), root().join("docs/guide/README.md")];
    docs.extend(chapters());
    for doc in docs {
        let text = std::fs::read_to_string(&doc).unwrap_or_default();
        let dir = doc.parent().unwrap_or(Path::new("."));
        for l in links(&text) {
            assert!(dir.join(&l).exists(), "{}: the link {l} leads nowhere", doc.display());
        }
    }
}

/// Code spans are not links; links beside them are.
#[test]
fn links_skip_code() {
    let text = "`ms[j, k](t, n)` and [the guide](docs/guide/README.md)\n```\n[x](nowhere)\n```\n[y](b.md)";
    assert_eq!(links(text), ["docs/guide/README.md", "b.md"]);
}

/// The README stays a front door: at most 250 lines.
#[test]
fn the_readme_is_short() {
    let n = std::fs::read_to_string(root().join("README.md")).unwrap_or_default().lines().count();
    assert!((20..=250).contains(&n), "README.md has {n} lines");
}

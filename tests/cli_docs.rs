//! docs/cli.md and the `--help` texts say the same: every option each command's help lists is
//! documented in that command's section, and every exit code the help mentions is in the table.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

fn help(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_mrimp"))
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot start mrimp: {e}"));
    assert!(o.status.success(), "{args:?}");
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn docs() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/cli.md"))
        .unwrap_or_default()
}

/// The section of docs/cli.md for `command` (from its heading to the next `## `).
fn section<'a>(docs: &'a str, command: &str) -> &'a str {
    let head = format!("## `mrimp {command}");
    let start = docs
        .find(&head)
        .unwrap_or_else(|| panic!("no section {head}"));
    let rest = &docs[start + head.len()..];
    &rest[..rest.find("\n## ").unwrap_or(rest.len())]
}

/// `--long` options listed in a help text (the lines of its Options block).
fn options(help: &str) -> BTreeSet<String> {
    // Option lines are indented 2 (with a short flag) or 6 spaces; wrapped descriptions
    // deeper, after-help text not at all.
    help.lines()
        .filter(|l| (1..=6).contains(&(l.len() - l.trim_start().len())))
        .map(str::trim_start)
        .filter(|l| l.starts_with('-'))
        .filter_map(|l| {
            l.split([' ', ','])
                .find(|w| w.starts_with("--"))
                .map(str::to_owned)
        })
        .filter(|o| o != "--help" && o != "--version")
        .collect()
}

/// Exit codes named in a help text's "Exit codes:" paragraph.
fn exit_codes(help: &str) -> BTreeSet<u8> {
    let para = help.split("Exit codes:").nth(1).unwrap_or_default();
    let para = para.split("\n\n").next().unwrap_or_default();
    para.split(|c: char| !c.is_ascii_digit())
        .filter_map(|w| w.parse().ok())
        .filter(|c| *c <= 9 || *c == 130)
        .collect()
}

#[test]
fn every_option_of_every_command_is_documented() {
    let docs = docs();
    let top = help(&["--help"]);
    for command in ["inspect", "dynamics", "run", "sweep", "compare", "report"] {
        assert!(top.contains(command), "{command} not in mrimp --help");
        let h = help(&[command, "--help"]);
        let documented = section(&docs, command);
        let opts = options(&h);
        // `report` takes no options besides --help
        assert!(
            command == "report" || !opts.is_empty(),
            "{command}: no options parsed from\n{h}"
        );
        for o in opts {
            assert!(
                documented.contains(&format!("`{o}")),
                "{command} {o} not in docs/cli.md"
            );
        }
    }
}

#[test]
fn the_exit_codes_of_the_help_are_the_documented_ones() {
    let docs = docs();
    let table: BTreeSet<u8> = docs
        .lines()
        .filter_map(|l| l.strip_prefix("| "))
        .filter_map(|l| l.split(' ').next()?.parse().ok())
        .collect();
    assert_eq!(
        table,
        [0, 1, 2, 3, 4, 130].into_iter().collect::<BTreeSet<u8>>()
    );
    for args in [
        &["--help"][..],
        &["inspect", "--help"],
        &["dynamics", "--help"],
        &["run", "--help"],
        &["sweep", "--help"],
        &["compare", "--help"],
    ] {
        let codes = exit_codes(&help(args));
        assert!(!codes.is_empty(), "{args:?}: no exit codes in the help");
        assert!(
            codes.is_subset(&table),
            "{args:?}: {codes:?} vs docs {table:?}"
        );
    }
    // The top-level help lists all of them.
    assert_eq!(exit_codes(&help(&["--help"])), table);
}

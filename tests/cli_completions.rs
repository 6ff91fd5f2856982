//! `georibbon completions` and `georibbon man`: generated from the command definition,
//! they name every subcommand.

mod common;

use common::georibbon;

/// The subcommands, from `georibbon --help`.
fn subcommands() -> Vec<String> {
    let out = georibbon(&["--help"]);
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    let mut names = Vec::new();
    let mut in_list = false;
    for line in text.lines() {
        if line.starts_with("Commands:") {
            in_list = true;
            continue;
        }
        if in_list {
            if line.trim().is_empty() {
                break;
            }
            if let Some(name) = line
                .strip_prefix("  ")
                .and_then(|l| l.split_whitespace().next())
            {
                if !line.starts_with("   ") && name != "help" {
                    names.push(name.to_string());
                }
            }
        }
    }
    assert!(
        names.len() >= 10,
        "subcommands from --help: {names:?}\n{text}"
    );
    names
}

#[test]
fn bash_completion_is_valid_bash_and_names_every_subcommand() {
    let out = georibbon(&["completions", "bash"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let script = String::from_utf8(out.stdout).unwrap();
    for name in subcommands() {
        assert!(script.contains(&name), "bash completion lacks {name}");
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("georibbon.bash");
    std::fs::write(&path, &script).unwrap();
    let check = std::process::Command::new("bash")
        .arg("-n")
        .arg(&path)
        .output()
        .expect("bash");
    assert!(
        check.status.success(),
        "bash -n: {}",
        String::from_utf8_lossy(&check.stderr)
    );
    for shell in ["zsh", "fish", "elvish", "powershell"] {
        let out = georibbon(&["completions", shell]);
        assert!(out.status.success() && !out.stdout.is_empty(), "{shell}");
    }
}

#[test]
fn man_pages_one_per_subcommand() {
    let dir = tempfile::tempdir().unwrap();
    let out = georibbon(&["man", dir.path().to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut want = vec!["georibbon".to_string()];
    want.extend(subcommands().iter().map(|s| format!("georibbon-{s}")));
    for name in want {
        let page = std::fs::read_to_string(dir.path().join(format!("{name}.1")))
            .unwrap_or_else(|e| panic!("{name}.1: {e}"));
        assert!(
            page.starts_with(".ie") || page.contains(".TH"),
            "{name}.1 is roff"
        );
        assert!(page.contains(&format!(".TH {name}")), "{name}.1 title");
    }
    let missing = dir.path().join("nope");
    let out = georibbon(&["man", missing.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("not a folder"), "{err}");
}

/// Every command's `--help` is written for its reader: the library's doc comments that
/// clap shows (the option values' descriptions) carry no rustdoc link syntax
/// (`` [`DrapeError`] ``, `[text](path)`).
#[test]
fn help_texts_carry_no_rustdoc_links() {
    let mut commands: Vec<Vec<String>> = subcommands().into_iter().map(|c| vec![c]).collect();
    commands.push(vec!["patch".into(), "coons".into()]);
    assert!(commands.len() > 10, "{commands:?}");
    for c in commands {
        let mut args: Vec<&str> = c.iter().map(String::as_str).collect();
        args.push("--help");
        let out = georibbon(&args);
        assert!(out.status.success(), "georibbon {args:?}");
        let text = String::from_utf8_lossy(&out.stdout);
        for (n, line) in text.lines().enumerate() {
            assert!(
                !line.contains("[`") && !line.contains("](super)") && !line.contains("](crate"),
                "georibbon {} --help, line {}: rustdoc link in {line:?}",
                c.join(" "),
                n + 1
            );
        }
    }
}

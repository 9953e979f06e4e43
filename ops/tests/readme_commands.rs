//! Every `hri ...` line in the README's shell blocks is accepted by the
//! real binary (subcommands, flags and closed-set values as written) and
//! every file it names is in the checkout, so the walkthroughs cannot rot
//! while the CLI changes. `fleet_e2e.rs` runs the by-hand topology itself.

mod common;

use std::path::Path;

/// The `hri` command lines of the README's ```sh blocks, without
/// comments: (line number, arguments after `hri`).
fn readme_commands(readme: &str) -> Vec<(usize, Vec<String>)> {
    let mut out = Vec::new();
    let mut in_sh = false;
    for (i, line) in readme.lines().enumerate() {
        let t = line.trim();
        if t.starts_with("```") {
            in_sh = !in_sh && t == "```sh";
            continue;
        }
        if !in_sh {
            continue;
        }
        let code = t.split(" #").next().unwrap_or("").trim();
        if let Some(rest) = code.strip_prefix("hri ") {
            // The command ends where the shell takes over (a redirection
            // or pipe).
            let args = rest
                .split_whitespace()
                .take_while(|w| !matches!(*w, ">" | ">>" | "<" | "|" | "&&" | ";" | "&"))
                .map(str::to_owned)
                .collect();
            out.push((i + 1, args));
        }
    }
    out
}

#[test]
fn every_readme_command_parses_and_names_files_that_exist() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let commands = readme_commands(&readme);
    // The by-hand walkthrough and the secured fleet, at least.
    assert!(commands.len() >= 9, "{} hri lines found", commands.len());
    for (line, args) in &commands {
        for a in args {
            if a.starts_with("configs/") {
                assert!(
                    root.join(a).exists(),
                    "README.md:{line}: {a} is not in the checkout"
                );
            }
        }
        let mut with_help: Vec<&str> = args.iter().map(String::as_str).collect();
        with_help.push("--help");
        let (code, stdout, stderr) = common::hri(&with_help);
        assert_eq!(
            code,
            0,
            "README.md:{line}: `hri {}` is not accepted:\n{stderr}",
            args.join(" ")
        );
        assert!(stdout.contains("Usage"), "README.md:{line}: {stdout}");
    }
}

#[test]
fn the_parser_finds_commands_and_skips_comments_and_other_blocks() {
    let md = "text\n```sh\nhri fleet --config a.toml status   # comment\ncargo test\n\
              hri completions bash > out\n```\n```text\nhri not-this\n```\n";
    assert_eq!(
        readme_commands(md),
        [
            (
                3,
                vec![
                    "fleet".into(),
                    "--config".into(),
                    "a.toml".into(),
                    "status".into()
                ]
            ),
            (5, vec!["completions".into(), "bash".into()]),
        ]
    );
}

//! The README's examples run through the real binary, so they cannot rot.

use std::process::Command;

#[test]
fn readme_console_examples_run() {
    let root = env!("CARGO_MANIFEST_DIR");
    let readme = std::fs::read_to_string(format!("{root}/README.md")).unwrap();
    let mut in_console = false;
    let mut ran = 0;
    for line in readme.lines() {
        if line.starts_with("```") {
            in_console = line.trim() == "```console";
            continue;
        }
        let Some(command) = line.strip_prefix("$ pancat ").filter(|_| in_console) else {
            continue;
        };
        let args: Vec<&str> = command.split_whitespace().collect();
        let out = Command::new(env!("CARGO_BIN_EXE_pancat"))
            .args(&args)
            .current_dir(root)
            .output()
            .unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "`pancat {command}` failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(!stdout.contains("NaN"), "`pancat {command}` printed NaN");
        ran += 1;
    }
    assert!(ran >= 5, "found only {ran} README examples");
}

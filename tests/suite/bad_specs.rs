//! The corpus of bad specs (`tests/bad_specs/*.ron`): each must be refused by `cohort check`
//! with exit code 2, no panic, a message that names the file and the line and column, and the
//! words its first line promises (`// expect: ...`). Cases that cannot be files in the
//! repository (an invalid UTF-8 byte, a byte-order mark) are made here.

use std::path::{Path, PathBuf};
use std::process::Command;

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_specs")
}

/// `cohort check FILE`: exit code and stderr.
fn check(file: &Path) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cohort")).arg("check").arg(file).output().expect("cohort runs");
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// The error's message: from the `×` line to the excerpt, without miette's margins.
fn message(stderr: &str) -> String {
    let mut lines = Vec::new();
    let mut inside = false;
    for line in stderr.lines() {
        if line.contains('×') {
            inside = true;
        }
        if line.contains('╭') {
            break;
        }
        if inside {
            lines.push(line.replace(['×', '│'], " ").trim().to_string());
        }
    }
    lines.join(" ")
}

/// Whether the message holds `FILE:LINE:COLUMN:` or `(line LINE, column COLUMN)`.
fn located(message: &str, file: &str) -> bool {
    let number_then = |text: &str, end: char| {
        let digits: String = text.chars().take_while(char::is_ascii_digit).collect();
        !digits.is_empty() && text[digits.len()..].starts_with(end)
    };
    let colon = message
        .split(&format!("{file}:"))
        .skip(1)
        .any(|rest| number_then(rest, ':') && rest.split_once(':').is_some_and(|(_, col)| number_then(col, ':')));
    let words = message.split("(line ").skip(1).any(|rest| {
        number_then(rest, ',') && rest.split_once(", column ").is_some_and(|(_, col)| number_then(col, ')'))
    });
    colon || words
}

#[test]
fn every_bad_spec_is_refused_with_a_located_message_that_says_what_is_wrong() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(corpus())
        .expect("the corpus exists")
        .map(|e| e.expect("an entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    files.sort();
    assert!(files.len() >= 60, "the corpus holds {} specs; it must hold at least 60", files.len());
    let mut failures = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).expect("readable");
        let expect =
            text.lines().next().and_then(|l| l.strip_prefix("// expect: ")).expect("a first line `// expect: ...`");
        let (code, stderr) = check(file);
        let name = file.file_name().expect("a name").to_string_lossy().into_owned();
        let message = message(&stderr);
        let problem = if stderr.contains("panicked") {
            Some("panicked".to_string())
        } else if code != Some(2) {
            Some(format!("exit code {code:?}, not 2"))
        } else if !message.contains(expect) {
            Some(format!("the message lacks `{expect}`"))
        } else if !message.contains(&name) {
            Some("the message does not name the file".to_string())
        } else if !located(&message, &name) {
            Some("the message gives no line and column".to_string())
        } else {
            None
        };
        if let Some(p) = problem {
            failures.push(format!("{name}: {p}\n    {message}"));
        }
    }
    assert!(failures.is_empty(), "{} of {} bad specs:\n{}", failures.len(), files.len(), failures.join("\n"));
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cohort-bad-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    dir
}

fn paper_bytes() -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/paper_section5.ron")).expect("the paper spec")
}

#[test]
fn an_invalid_utf8_byte_is_located_and_a_byte_order_mark_is_accepted() {
    let dir = scratch("utf8");
    let mut bytes = paper_bytes();
    let at = bytes.windows(7).position(|w| w == b"name: \"").expect("a name") + 7;
    bytes.insert(at, 0xff);
    let bad = dir.join("bad_byte.ron");
    std::fs::write(&bad, &bytes).unwrap();
    let (code, stderr) = check(&bad);
    let line = bytes[..at].iter().filter(|&&b| b == b'\n').count() + 1;
    let column = at - bytes[..at].iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1) + 1;
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains(&format!("bad_byte.ron:{line}:{column}: byte 0xff is not UTF-8")), "{stderr}");

    let mut with_bom = vec![0xef, 0xbb, 0xbf];
    with_bom.extend(paper_bytes());
    let bom = dir.join("bom.ron");
    std::fs::write(&bom, with_bom).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_cohort")).arg("check").arg(&bom).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn a_caret_in_multibyte_text_points_at_the_character_and_a_deep_nesting_is_shown_in_a_short_window() {
    let dir = scratch("caret");
    let text = String::from_utf8(paper_bytes()).unwrap().replacen(
        "description: \"Paper",
        "description: \"Päpér\", bogus: \"x",
        1,
    );
    let file = dir.join("caret.ron");
    std::fs::write(&file, &text).unwrap();
    let (_, stderr) = check(&file);
    let line = text.lines().position(|l| l.contains("bogus")).unwrap();
    let column = text.lines().nth(line).unwrap().split("bogus").next().unwrap().chars().count() + 1;
    assert!(stderr.contains(&format!("caret.ron:{}:{column}:", line + 1)), "{stderr}");
    // the caret stands under the `b` of bogus: the same number of characters in
    let shown = stderr.lines().find(|l| l.contains("bogus: \"x")).expect("the line is shown");
    let caret = stderr.lines().find(|l| l.contains('┬')).expect("a caret");
    let col_of = |l: &str, pat: &str| l.split(pat).next().unwrap().chars().count();
    assert_eq!(col_of(caret, "┬"), col_of(shown, "bogus"), "{stderr}");

    let deep = String::from_utf8(paper_bytes()).unwrap().replacen(
        "\"uav2\": [\"uav1\"]",
        &format!("\"uav2\": [{}{}]", "[".repeat(100_000), "]".repeat(100_000)),
        1,
    );
    let file = dir.join("deep.ron");
    std::fs::write(&file, deep).unwrap();
    let (code, stderr) = check(&file);
    assert_eq!(code, Some(2));
    assert!(stderr.contains("nest deeper than any spec needs"), "{}", &stderr[..stderr.len().min(2000)]);
    assert!(!stderr.contains("recursion_limit"), "no advice to change RON's limit");
    assert!(stderr.len() < 4000, "the error is {} bytes long", stderr.len());
    std::fs::remove_dir_all(dir).ok();
}

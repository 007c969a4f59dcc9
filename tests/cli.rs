//! The command-line tool: success on good input, a one-line error and exit 1 on bad input,
//! never a panic trace.

use std::process::Command;

fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_blastfield"))
        .args(args)
        .output()
        .expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn inspect_and_fracture_the_teapot() {
    let (code, out, _) = run(&["inspect", "teapot"]);
    assert_eq!(code, 0);
    assert!(out.contains("triangles   123552"), "{out}");
    let (code, out, _) = run(&["fracture", "teapot", "--pieces", "40", "--seed", "3"]);
    assert_eq!(code, 0);
    assert!(out.contains("requested 40"), "{out}");
    let (code, out, _) = run(&["simulate", "teapot", "--seconds", "0.5"]);
    assert_eq!(code, 0);
    assert!(out.contains("50 steps"), "{out}");
}

#[test]
fn bad_input_is_one_line_and_exit_1() {
    let dir = std::env::temp_dir().join(format!("blastfield-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.glb");
    std::fs::write(&bad, b"glTF\x02\x00\x00\x00\xff\xff\xff\x7fnot really").unwrap();
    for args in [
        vec!["inspect", bad.to_str().unwrap()],
        vec!["inspect", "/nonexistent/model.glb"],
        vec!["fracture", "teapot", "--pieces", "0"],
    ] {
        let (code, out, err) = run(&args);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(out.is_empty() || !out.contains("panicked"));
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let (code, _, err) = run(&["explode"]);
    assert_eq!(code, 2);
    assert!(err.contains("usage"));
}

#[test]
fn bake_writes_a_glb_and_rejects_bad_numbers() {
    let dir = std::env::temp_dir().join(format!("blastfield-bake-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("small.glb");
    let path = out.to_str().unwrap();
    let (code, stdout, err) = run(&[
        "bake",
        "--pieces",
        "12",
        "--seconds",
        "0.5",
        "--fps",
        "10",
        "--out",
        path,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("bytes") && stdout.contains("keys"),
        "{stdout}"
    );
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[..4], b"glTF");
    for args in [
        vec!["bake", "--fps", "0", "--out", path],
        vec!["bake", "--seconds", "-1", "--out", path],
        vec!["bake", "teapot", "--seconds", "601", "--out", path],
    ] {
        let (code, _, err) = run(&args);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

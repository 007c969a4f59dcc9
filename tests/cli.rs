//! The command-line tool: success on good input, a one-line error and exit 1 on bad input,
//! never a panic trace.

#[cfg(feature = "gpu")]
#[path = "common/gpu.rs"]
mod gpu;
#[path = "common/gltf.rs"]
mod model_support;

use std::process::Command;

use model_support::Builder;
use serde_json::json;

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

/// A `.gltf` whose buffer sits in a folder under a percent-encoded UTF-8 name is read from
/// beside it.
#[test]
fn a_gltf_reads_its_percent_encoded_buffer_from_a_folder() {
    let dir = std::env::temp_dir().join(format!("blastfield-uri-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("bin dir")).unwrap();
    let mut b = Builder::new();
    let p = b.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0], 3);
    let mesh = b.mesh(json!([{"attributes": {"POSITION": p}}]));
    let node = b.node(json!({ "mesh": mesh }));
    b.root(node);
    std::fs::write(dir.join("bin dir/Unicode \u{2764} mesh.bin"), &b.bin).unwrap();
    let gltf = dir.join("model.gltf");
    std::fs::write(
        &gltf,
        b.gltf_external("./bin%20dir/Unicode%20%E2%9D%A4%20mesh.bin"),
    )
    .unwrap();
    let (code, out, err) = run(&["inspect", gltf.to_str().unwrap(), "--pieces", "8"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("triangles   1\n"), "{out}");
    std::fs::remove_dir_all(&dir).ok();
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
    let has = |b: &[u8], s: &str| b.windows(s.len()).any(|w| w == s.as_bytes());
    assert!(has(&bytes, "EXT_meshopt_compression") && has(&bytes, "KHR_mesh_quantization"));
    // --uncompressed: the plain form, larger and without the extensions.
    let small = ["bake", "--pieces", "12", "--seconds", "0.5", "--fps", "10"];
    let (code, _, err) = run(&[&small[..], &["--uncompressed", "--out", path]].concat());
    assert_eq!(code, 0, "{err}");
    let plain = std::fs::read(&out).unwrap();
    assert!(!has(&plain, "EXT_meshopt_compression") && plain.len() > bytes.len());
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

/// docs/cli.md describes every command and option the tool's usage lists, and no other.
#[test]
fn docs_cli_describes_every_command_and_option() {
    let docs = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/cli.md"))
        .expect("docs/cli.md");
    let (code, usage, _) = run(&["--help"]);
    assert_eq!(code, 0);
    let words = |text: &str| -> std::collections::BTreeSet<String> {
        text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
            .filter(|w| w.starts_with("--") && w[2..].starts_with(|c: char| c.is_ascii_lowercase()))
            .map(str::to_owned)
            .collect()
    };
    // The page's own lines that run cargo name cargo's options, not the tool's.
    let prose = docs
        .lines()
        .filter(|l| !l.starts_with("cargo "))
        .collect::<Vec<_>>()
        .join("\n");
    let (used, documented) = (words(&usage), words(&prose));
    let missing: Vec<_> = used.difference(&documented).collect();
    assert!(
        missing.is_empty(),
        "docs/cli.md does not describe {missing:?}"
    );
    let stale: Vec<_> = documented.difference(&used).collect();
    assert!(
        stale.is_empty(),
        "docs/cli.md names options the tool lacks: {stale:?}"
    );
    for line in usage
        .lines()
        .filter(|l| l.trim_start().starts_with("blastfield "))
    {
        let command = line.split_whitespace().nth(1).unwrap();
        assert!(
            docs.contains(&format!("| `{command}")),
            "docs/cli.md has no row for `{command}`"
        );
    }
}

#[test]
fn the_parameter_reference_in_docs_is_generated_from_the_table() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/parameters.md"))
        .expect("docs/parameters.md (make docs writes it)");
    assert_eq!(
        text,
        blastfield::sim::params::markdown_reference(),
        "docs/parameters.md is stale: run `make docs`"
    );
}

#[test]
fn simulate_reports_the_look_as_one_json_object() {
    let (code, out, err) = run(&[
        "simulate",
        "teapot",
        "--param",
        "tau=0.005",
        "--param",
        "u = 30",
        "--report",
        "0.14,0.28,0.45,1",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object");
    assert_eq!(v["model"], "teapot");
    assert!((v["diagonal"].as_f64().unwrap() - 0.41).abs() < 0.01);
    assert_eq!(v["time_scale"], 1.0);
    let times = v["times"].as_array().unwrap();
    assert_eq!(times.len(), 4);
    for (m, t) in times.iter().zip([0.14, 0.28, 0.45, 1.0]) {
        assert!((m["t"].as_f64().unwrap() - t).abs() < 0.006, "{m}");
        for key in ["disp", "disp_p90", "rot", "in_view", "resting", "max_speed"] {
            assert!(m[key].as_f64().unwrap().is_finite(), "{key} in {m}");
        }
    }
    // --report-scaled multiplies reference times by the model's time scale (√(L/L_ref)):
    // the teapot in centimetres is a hundredth of the size, a tenth of the time.
    let (code, out, err) = run(&[
        "simulate",
        "teapot",
        "--units",
        "cm",
        "--report-scaled",
        "0.14,0.45",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert!(
        (v["time_scale"].as_f64().unwrap() - 0.1).abs() < 1e-4,
        "{v}"
    );
    assert!(
        (v["times"][1]["t"].as_f64().unwrap() - 0.045).abs() < 1e-3,
        "{v}"
    );
}

#[test]
fn simulate_positions_lists_every_fragment_centre_in_order() {
    let centres = |seconds: &str| -> (f64, Vec<[f64; 3]>) {
        let (code, out, err) = run(&[
            "simulate",
            "teapot",
            "--pieces",
            "12",
            "--seconds",
            seconds,
            "--positions",
        ]);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object");
        let positions = v["positions"].as_array().unwrap().iter().map(|p| {
            let p = p.as_array().unwrap();
            std::array::from_fn(|k| p[k].as_f64().unwrap())
        });
        (v["time"].as_f64().unwrap(), positions.collect())
    };
    let (t0, rest) = centres("0.01");
    let (t1, moved) = centres("0.3");
    assert!((t0 - 0.01).abs() < 1e-4, "{t0}");
    assert!((t1 - 0.3).abs() < 1e-4, "{t1}");
    assert!(rest.len() >= 12, "{} fragments", rest.len());
    assert_eq!(rest.len(), moved.len());
    // After one step the centres lie within the 0.41 m teapot; 0.3 s later most have moved.
    assert!(rest.iter().flatten().all(|x| x.abs() < 0.5));
    let far = rest
        .iter()
        .zip(&moved)
        .filter(|(a, b)| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt() > 0.01)
        .count();
    assert!(far * 2 > rest.len(), "{far} of {} moved", rest.len());
}

#[test]
fn bad_parameters_are_one_line_errors_that_name_the_parameter() {
    for (args, needle) in [
        (&["simulate", "teapot", "--param", "tau=-1"][..], "tau"),
        (
            &["simulate", "teapot", "--param", "extent=1e-30"][..],
            "extent",
        ),
        (
            &["simulate", "teapot", "--param", "nonsense=1"][..],
            "nonsense",
        ),
        (&["simulate", "teapot", "--param", "u=abc"][..], "u"),
        (&["simulate", "teapot", "--param", "u"][..], "NAME=VALUE"),
        (
            &["simulate", "teapot", "--mode", "sideways"][..],
            "relative",
        ),
        (&["simulate", "teapot", "--units", "furlong"][..], "cm"),
        (&["simulate", "teapot", "--report", "0.1,x"][..], "time"),
    ] {
        let (code, _, err) = run(args);
        assert!(code == 1 || code == 2, "{args:?}: exit {code}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(err.lines().count() <= 20, "{args:?}: {err}");
    }
}

#[cfg(feature = "gpu")]
#[test]
fn figure_draws_the_blast_at_the_paper_times() {
    if gpu::skipped("figure_draws_the_blast_at_the_paper_times") {
        return;
    }
    let out = std::env::temp_dir().join(format!("blastfield-figure-{}.png", std::process::id()));
    let path = out.to_str().unwrap();
    let (code, stdout, err) = run(&[
        "figure", "teapot", "--pieces", "30", "--size", "96x54", "--out", path,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("0.140 s, 0.280 s, 0.450 s"), "{stdout}");
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    // Three 96 px panels, 2 px apart.
    assert_eq!(
        u32::from_be_bytes(bytes[16..20].try_into().unwrap()),
        3 * 96 + 2 * 2
    );
    assert_eq!(u32::from_be_bytes(bytes[20..24].try_into().unwrap()), 54);
    let _ = std::fs::remove_file(&out);
}

/// Without the GPU layer the tool still simulates and bakes, and `figure` says why it cannot.
#[cfg(not(feature = "gpu"))]
#[test]
fn figure_without_the_gpu_feature_is_a_clear_error() {
    let (code, _, err) = run(&["figure", "teapot", "--pieces", "30"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("without the `gpu` feature"), "{err}");
}

#[test]
fn a_closed_output_pipe_ends_the_tool_quietly() {
    use std::io::Read;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_blastfield"))
        .args(["params"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Read one byte, then close the pipe, as `| head -c 1` does.
    let mut out = child.stdout.take().unwrap();
    let mut byte = [0u8; 1];
    out.read_exact(&mut byte).unwrap();
    drop(out);
    let status = child.wait().unwrap();
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    assert!(
        !err.contains("panicked") && !err.contains("Broken pipe"),
        "{err}"
    );
    assert!(status.success() || status.code().is_none(), "{status:?}");
}

#[cfg(feature = "gpu")]
#[test]
fn simulate_with_the_gpu_solver_ends_where_the_cpu_does() {
    if gpu::skipped("simulate_with_the_gpu_solver_ends_where_the_cpu_does") {
        return;
    }
    // With `topple` off: whether a piece at rest stands is a discrete test that the GPU's
    // twin takes apart from the CPU's now and then (tests/compute_sim.rs measures it).
    let centres = |solver: &str| -> Vec<[f64; 3]> {
        let (code, out, err) = run(&[
            "simulate",
            "teapot",
            "--pieces",
            "24",
            "--seconds",
            "0.6",
            "--param",
            "topple=0",
            "--positions",
            "--solver",
            solver,
        ]);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object");
        assert!((v["time"].as_f64().unwrap() - 0.6).abs() < 1e-4);
        let p = v["positions"].as_array().unwrap();
        p.iter()
            .map(|p| std::array::from_fn(|k| p[k].as_f64().unwrap()))
            .collect()
    };
    let (cpu, gpu) = (centres("cpu"), centres("gpu"));
    assert_eq!(cpu.len(), gpu.len());
    // Within 1e-4 of the 0.41 m teapot's diagonal (0.41 m).
    let worst = cpu
        .iter()
        .zip(&gpu)
        .map(|(a, b)| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    assert!(
        worst < 0.41e-4,
        "the GPU's centres are {worst} m from the CPU's"
    );
    let (code, out, _) = run(&["simulate", "teapot", "--seconds", "0.2", "--solver", "gpu"]);
    assert_eq!(code, 0);
    assert!(out.contains("solver          gpu: "), "{out}");
    // Usage errors, exit 2, with the reason.
    for (args, needle) in [
        (
            &["simulate", "teapot", "--solver", "quantum"][..],
            "cpu or gpu",
        ),
        (&["bake", "--solver", "gpu"][..], "bit for bit"),
        (
            &["simulate", "teapot", "--report", "0.1", "--solver", "gpu"][..],
            "without --report",
        ),
    ] {
        let (code, _, err) = run(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[cfg(not(feature = "gpu"))]
#[test]
fn without_the_gpu_feature_the_gpu_solver_is_refused_in_words() {
    let (code, _, err) = run(&["simulate", "teapot", "--solver", "gpu"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("no GPU"), "{err}");
}

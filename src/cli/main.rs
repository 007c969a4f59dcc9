//! `blastfield` command-line tool: inspect models, cut them, and run the simulation natively.
//!
//! ```text
//! blastfield inspect MODEL                       meshes, triangles, bounds, materials, warnings
//! blastfield fracture MODEL [--pieces N] [--seed S] [--thickness M] [--parts]
//! blastfield simulate MODEL [--pieces N] [--seconds S] [--seed S] [--report T,T…] [--report-scaled T,T…] [--positions] [--solver cpu|gpu]
//! blastfield bake [MODEL] [--pieces N] [--seed S] [--seconds S] [--fps F] [--every-step] [--uncompressed] [--out FILE]
//! blastfield figure MODEL [--times T,T…] [--size WxH] [--view start|side] [--out FILE]   the blast drawn at those times
//! blastfield params                              the parameter reference (Markdown)
//! every command that simulates: [--param NAME=VALUE]… [--mode relative|absolute] [--units m|cm|mm|in]
//! ```
//! MODEL is a `.glb`/`.gltf` path or `teapot` for the built-in Utah teapot (the default of
//! `bake`, which writes an animated `.glb`, `blast.glb` unless `--out` says otherwise). Exit status 0 on
//! success, 1 with a one-line message on bad input, 2 on bad usage.

use std::collections::HashMap;
use std::path::Path;
use std::process::ExitCode;

use blastfield::fracture::FractureParams;
use blastfield::model::Mesh;
use blastfield::scene::{in_metres, Settings};
use blastfield::session::{monotonic_ms, Model, Session, Solver};
use blastfield::sim::{params, ModelScale, ScaleMode, Units};

/// `println!` that ends the program quietly (status 0) when standard output is closed, as
/// `cat` and `grep` do under `| head`, instead of panicking with "Broken pipe".
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        if writeln!(std::io::stdout(), $($arg)*).is_err() {
            std::process::exit(0);
        }
    }};
}

mod commands;

use commands::{bake, cut, figure, inspect, simulate};

const USAGE: &str = "usage:
  blastfield inspect MODEL
  blastfield fracture MODEL [--pieces N] [--seed S] [--thickness M] [--parts]
  blastfield simulate MODEL [--pieces N] [--seed S] [--seconds S] [--report T,T,…] [--report-scaled T,T,…] [--positions] [--solver cpu|gpu]
  blastfield bake [MODEL] [--pieces N] [--seed S] [--seconds S] [--fps F] [--every-step] [--uncompressed] [--out FILE]
  blastfield figure MODEL [--pieces N] [--seed S] [--times T,T,…] [--size WxH] [--view start|side] [--out FILE]
  blastfield params
MODEL: a .glb or .gltf file, or `teapot` (built in; the default of `bake`)
every command: [--param NAME=VALUE]… (repeatable; `blastfield params` lists them)
  [--mode relative|absolute] (relative, the default: values are for the 0.41 m teapot and
  scale with the model; absolute: SI values as given) [--units m|cm|mm|in] (the file's unit)
simulate --report: one JSON object with the look at each simulated time (s);
  --report-scaled: the same at reference times × the model's time scale;
  --positions: one JSON object with every fragment's centre (m) after --seconds (default 2),
  {\"time\", \"positions\": [[x, y, z], …]} in fragment order; --solver gpu: compute shaders
bake: writes the blast as an animated .glb (default: 3 s at 30 fps into blast.glb), compact
  (KHR_mesh_quantization + EXT_meshopt_compression) unless --uncompressed
figure: the blast at each time side by side as PNG (default 0.14,0.28,0.45 × the model's time
  scale, 480x270 panels, figure.png); --view side: level with the model's mid-height";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Usage(msg)) => {
            eprintln!("blastfield: {msg}\n{USAGE}");
            ExitCode::from(2)
        }
        Err(Failure::Input(msg)) => {
            eprintln!("blastfield: {msg}");
            ExitCode::from(1)
        }
    }
}

enum Failure {
    Usage(String),
    Input(String),
}

struct Options {
    model: String,
    pieces: u32,
    seed: u64,
    settings: Settings,
    /// `--param` values in order, applied once the model's size is known.
    params: Vec<(String, f32)>,
    parts: bool,
    report: Option<(Vec<f32>, bool)>,
    positions: bool,
    times: Option<Vec<f32>>,
    size: (u32, u32),
    seconds: Option<f32>,
    fps: f32,
    every_step: bool,
    uncompressed: bool,
    out: String,
    solver: Solver,
    /// `figure --view side`: level with the model's mid-height (else the start view).
    side: bool,
}

/// `figure --view`: `start` (false) or `side` (true).
fn side_view(v: &str) -> Result<bool, Failure> {
    match v {
        "start" => Ok(false),
        "side" => Ok(true),
        _ => Err(Failure::Usage(format!(
            "--view {v}: expected start or side"
        ))),
    }
}

/// `WxH`, each 16 to 4096.
fn size(v: &str) -> Result<(u32, u32), Failure> {
    v.split_once('x')
        .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
        .filter(|&(w, h): &(u32, u32)| (16..=4096).contains(&w) && (16..=4096).contains(&h))
        .ok_or_else(|| Failure::Usage(format!("--size {v}: expected WxH, each 16 to 4096")))
}

/// Parses the options of `cmd`; `bake` has a default MODEL and validates its own numbers
/// (bad values are input errors there, exit 1).
fn parse(cmd: &str, rest: &[String]) -> Result<Options, Failure> {
    let mut o = Options {
        model: String::new(),
        pieces: 86,
        seed: 1,
        settings: Settings::default(),
        params: Vec::new(),
        parts: false,
        report: None,
        positions: false,
        times: None,
        size: (480, 270),
        seconds: None,
        fps: 30.0,
        every_step: false,
        uncompressed: false,
        out: "blast.glb".to_owned(),
        solver: Solver::Cpu,
        side: false,
    };
    let mut it = rest.iter();
    while let Some(a) = it.next() {
        let mut value = |name: &str| {
            it.next()
                .cloned()
                .ok_or_else(|| Failure::Usage(format!("{name} needs a value")))
        };
        let num = |name: &str, v: String| -> Result<f64, Failure> {
            v.parse::<f64>()
                .map_err(|_| Failure::Usage(format!("{name}: `{v}` is not a number")))
        };
        match a.as_str() {
            "--pieces" => o.pieces = num("--pieces", value("--pieces")?)? as u32,
            "--seed" => o.seed = num("--seed", value("--seed")?)? as u64,
            "--thickness" => {
                let v = num("--thickness", value("--thickness")?)? as f32;
                o.params.push(("thickness".into(), v));
            }
            "--param" => {
                let kv = value("--param")?;
                let (k, v) = kv
                    .split_once('=')
                    .ok_or_else(|| Failure::Usage(format!("--param {kv}: expected NAME=VALUE")))?;
                let v = num(&format!("--param {k}"), v.trim().to_owned())? as f32;
                o.params.push((k.trim().to_owned(), v));
            }
            "--mode" => {
                let m = value("--mode")?;
                o.settings.mode = ScaleMode::parse(&m).ok_or_else(|| {
                    Failure::Usage(format!("--mode {m}: expected relative or absolute"))
                })?;
            }
            "--units" => {
                let u = value("--units")?;
                o.settings.units = Units::parse(&u).ok_or_else(|| {
                    Failure::Usage(format!("--units {u}: expected m, cm, mm or in"))
                })?;
            }
            flag @ ("--report" | "--report-scaled") => {
                let times = times(flag, &value(flag)?)?;
                o.report = Some((times, flag == "--report-scaled"));
            }
            "--positions" => o.positions = true,
            "--times" => o.times = Some(times("--times", &value("--times")?)?),
            "--size" => o.size = size(&value("--size")?)?,
            "--view" => o.side = side_view(&value("--view")?)?,
            "--solver" => {
                o.solver = Solver::parse(&value("--solver")?)
                    .map_err(|e| Failure::Usage(format!("--solver: {e}")))?;
            }
            "--seconds" => o.seconds = Some(num("--seconds", value("--seconds")?)? as f32),
            "--fps" => o.fps = num("--fps", value("--fps")?)? as f32,
            "--every-step" => o.every_step = true,
            "--uncompressed" => o.uncompressed = true,
            "--out" => o.out = value("--out")?,
            "--parts" => o.parts = true,
            s if s.starts_with("--") => return Err(Failure::Usage(format!("unknown option {s}"))),
            s if o.model.is_empty() => o.model = s.to_owned(),
            s => return Err(Failure::Usage(format!("unexpected argument {s}"))),
        }
    }
    if o.model.is_empty() && cmd == "bake" {
        o.model = "teapot".to_owned();
    }
    if o.model.is_empty() {
        return Err(Failure::Usage("no MODEL given".into()));
    }
    if o.solver == Solver::Gpu && (cmd != "simulate" || o.report.is_some()) {
        return Err(Failure::Usage(
            "--solver gpu is for `simulate` without --report: reports, bakes and figures step on the CPU, bit for bit reproducible".into(),
        ));
    }
    if cmd != "bake"
        && !o
            .seconds
            .is_none_or(|s| s.is_finite() && s > 0.0 && s <= 600.0)
    {
        return Err(Failure::Usage("--seconds must be in (0, 600]".into()));
    }
    Ok(o)
}

/// A comma-separated list of times in [0, 600] s.
fn times(flag: &str, list: &str) -> Result<Vec<f32>, Failure> {
    let t: Vec<f32> = list
        .split(',')
        .map(|t| {
            t.trim()
                .parse::<f32>()
                .ok()
                .filter(|t| t.is_finite() && (0.0..=600.0).contains(t))
                .ok_or_else(|| Failure::Usage(format!("{flag}: `{t}` is not a time in [0, 600] s")))
        })
        .collect::<Result<_, _>>()?;
    if t.is_empty() || t.len() > 16 {
        return Err(Failure::Usage(format!("{flag}: give 1 to 16 times")));
    }
    Ok(t)
}

/// Loads a model; a `.gltf`'s external files are read from its folder.
fn load(model: &str) -> Result<Model, Failure> {
    if model == "teapot" {
        return Ok(Model::teapot());
    }
    let path = Path::new(model);
    let bytes = std::fs::read(path).map_err(|e| Failure::Input(format!("{model}: {e}")))?;
    let mut resources: HashMap<String, Vec<u8>> = HashMap::new();
    if let Some(dir) = path.parent().filter(|_| model.ends_with(".gltf")) {
        // A file that does not parse gets its error from the load below.
        for name in blastfield::model::external_uris(&bytes).unwrap_or_default() {
            if let Ok(b) = std::fs::read(dir.join(&name)) {
                resources.insert(name, b);
            }
        }
    }
    Model::from_gltf(model, &bytes, &resources).map_err(|e| Failure::Input(e.to_string()))
}

/// The settings with every `--param` applied, each checked against its range: the
/// reference range in relative mode, the range scaled to the model (`scale`) in absolute
/// mode.
fn settings(o: &Options, scale: &ModelScale) -> Result<Settings, Failure> {
    let mut s = o.settings.clone();
    for (k, v) in &o.params {
        s.set(k, *v, scale)
            .map_err(|e| Failure::Input(e.to_string()))?;
    }
    Ok(s)
}

fn model_scale(mesh: &Mesh) -> ModelScale {
    mesh.bounds()
        .map(|b| ModelScale::of_box(b.min, b.max))
        .unwrap_or_default()
}

/// The cut (pieces, seed, parts). A scene sets the shell thickness itself; `fracture` and
/// `inspect`, which cut without one, pass [`effective_thickness`].
fn cut_params(o: &Options, thickness: f32) -> FractureParams {
    FractureParams {
        pieces: o.pieces,
        seed: o.seed,
        thickness,
        use_parts: o.parts,
        ..FractureParams::default()
    }
}

/// The shell thickness the parameters give `mesh` (in metres).
fn effective_thickness(o: &Options, mesh: &Mesh) -> Result<f32, Failure> {
    let scale = model_scale(mesh);
    let s = settings(o, &scale)?;
    Ok(scale.effective(&s.params, s.mode).thickness)
}

/// The session the page would have after loading `model` with these options.
fn session(o: &Options, model: Model) -> Result<Session, Failure> {
    let scale = model_scale(&in_metres(&model.mesh, o.settings.units));
    let settings = settings(o, &scale)?;
    let cut = cut_params(o, 0.0); // The scene cuts with the effective thickness.
    Session::open(model, cut, settings, monotonic_ms).map_err(|e| Failure::Input(e.to_string()))
}

fn run(args: &[String]) -> Result<(), Failure> {
    let Some((cmd, rest)) = args.split_first() else {
        return Err(Failure::Usage("no command given".into()));
    };
    match cmd.as_str() {
        "inspect" => inspect(&parse(cmd, rest)?),
        "fracture" => cut(&parse(cmd, rest)?),
        "simulate" => simulate(&parse(cmd, rest)?),
        "bake" => bake(&parse(cmd, rest)?),
        "figure" => figure(&parse(cmd, rest)?),
        "params" => {
            print!("{}", params::markdown_reference());
            Ok(())
        }
        "-h" | "--help" | "help" => {
            say!("{USAGE}");
            Ok(())
        }
        other => Err(Failure::Usage(format!("unknown command `{other}`"))),
    }
}

//! The WebGL2 build (feature `webgl2`) has no WGSL front end: every shader is parsed and
//! validated here, when the crate is built, and written as naga IR (postcard bytes) to
//! `$OUT_DIR/<name>.naga`, which `gpu::shader` hands wgpu. Other builds hand wgpu the WGSL.
//! It also sets `cfg(draw)` and `cfg(browser)`, the parts several features share.

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    // Two names for what several features share: `draw` (the renderer and the compute code:
    // `gpu`, or `webgl2`'s GL back end and naga IR) and `browser` (the browser handle over
    // any back end: `web` or `webgl2`).
    println!("cargo::rustc-check-cfg=cfg(draw)");
    println!("cargo::rustc-check-cfg=cfg(browser)");
    let on = |f: &str| std::env::var_os(format!("CARGO_FEATURE_{f}")).is_some();
    if on("GPU") || on("WEBGL2") {
        println!("cargo::rustc-cfg=draw");
    }
    if on("WEB") || on("WEBGL2") {
        println!("cargo::rustc-cfg=browser");
    }
    #[cfg(feature = "webgl2")]
    {
        // Every shader in the folder (a new file needs only its `gpu::shader::Shader`
        // variant, whose unit test checks that the two agree).
        println!("cargo::rerun-if-changed=shaders");
        let mut names: Vec<String> = std::fs::read_dir("shaders")
            .unwrap_or_else(|e| panic!("shaders: {e}"))
            .filter_map(|entry| {
                let path = entry.unwrap_or_else(|e| panic!("shaders: {e}")).path();
                let wgsl = path.extension().is_some_and(|x| x == "wgsl");
                wgsl.then(|| path.file_stem()?.to_str().map(str::to_owned))?
            })
            .collect();
        names.sort();
        for name in &names {
            ir::write(name);
        }
    }
}

#[cfg(feature = "webgl2")]
mod ir {
    use std::path::PathBuf;

    /// Parses and validates `shaders/<name>.wgsl`, then writes its IR. A shader that does not
    /// parse or validate fails the build with naga's message.
    pub fn write(name: &str) {
        let path = format!("shaders/{name}.wgsl");
        println!("cargo::rerun-if-changed={path}");
        let source = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let module = naga::front::wgsl::parse_str(&source)
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string_with_path(&source, &path)));
        validator()
            .validate(&module)
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string_with_path(&source, &path)));
        let bytes = postcard::to_allocvec(&module).unwrap_or_else(|e| panic!("{path}: {e}"));
        // What the renderer will read: the bytes read back must be a module that validates.
        let back: naga::Module =
            postcard::from_bytes(&bytes).unwrap_or_else(|e| panic!("{path}: read back: {e}"));
        validator()
            .validate(&back)
            .unwrap_or_else(|e| panic!("{path}: read back: {e}"));
        let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
        std::fs::write(out.join(format!("{name}.naga")), bytes)
            .unwrap_or_else(|e| panic!("{name}.naga: {e}"));
    }

    fn validator() -> naga::valid::Validator {
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::all(),
        )
    }
}

//! The crate's shaders as wgpu modules. Where wgpu has its WGSL front end (feature `gpu`:
//! native back ends, the browser's WebGPU) it gets the WGSL; the WebGL2 build (feature
//! `webgl2`) has none, and gets the naga IR that build.rs parsed and validated from the same
//! files when the crate was built.

/// WGSL of the renderer (mesh, ground, wave front, field slice).
pub const MESH_WGSL: &str = include_str!("../../shaders/mesh.wgsl");
/// WGSL of the field's compute passes.
pub const DOUGLAS_WGSL: &str = include_str!("../../shaders/douglas.wgsl");
/// WGSL of the fragments' compute passes.
pub const FRAGMENTS_WGSL: &str = include_str!("../../shaders/fragments.wgsl");

/// One of the crate's shaders (`shaders/*.wgsl`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shader {
    /// The renderer: mesh, ground, wave front, field slice.
    Mesh,
    /// The Douglas step and the gradient in compute shaders.
    Douglas,
    /// The wake-up and the fragments' step in compute shaders.
    Fragments,
}

impl Shader {
    /// Every shader, one per file of `shaders/`.
    pub const ALL: [Shader; 3] = [Shader::Mesh, Shader::Douglas, Shader::Fragments];

    /// Its file name.
    pub fn file(self) -> &'static str {
        match self {
            Shader::Mesh => "mesh.wgsl",
            Shader::Douglas => "douglas.wgsl",
            Shader::Fragments => "fragments.wgsl",
        }
    }

    /// Its WGSL source.
    pub fn wgsl(self) -> &'static str {
        match self {
            Shader::Mesh => MESH_WGSL,
            Shader::Douglas => DOUGLAS_WGSL,
            Shader::Fragments => FRAGMENTS_WGSL,
        }
    }

    /// Its module on `device`, labelled `label`.
    pub fn module(self, device: &wgpu::Device, label: &str) -> wgpu::ShaderModule {
        device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: self.source(),
        })
    }

    #[cfg(feature = "gpu")]
    fn source(self) -> wgpu::ShaderSource<'static> {
        wgpu::ShaderSource::Wgsl(self.wgsl().into())
    }

    /// # Panics
    /// If build.rs's bytes do not read back as a module: they are written by the same naga
    /// from the same files in the same build, so only a broken build can do that.
    #[cfg(all(feature = "webgl2", not(feature = "gpu")))]
    fn source(self) -> wgpu::ShaderSource<'static> {
        let bytes: &[u8] = match self {
            Shader::Mesh => include_bytes!(concat!(env!("OUT_DIR"), "/mesh.naga")),
            Shader::Douglas => include_bytes!(concat!(env!("OUT_DIR"), "/douglas.naga")),
            Shader::Fragments => include_bytes!(concat!(env!("OUT_DIR"), "/fragments.naga")),
        };
        let module: wgpu::naga::Module = postcard::from_bytes(bytes).unwrap_or_else(|e| {
            panic!(
                "{}: the IR made by build.rs does not read back: {e}",
                self.file()
            )
        });
        wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(module))
    }
}

/// What the layout tests read from a shader with naga (wgpu's own front end): its module,
/// its `const` values, its structs' sizes.
#[cfg(test)]
pub(crate) mod naga_layout {
    use super::Shader;

    /// `shader` parsed.
    pub fn module(shader: Shader) -> naga::Module {
        naga::front::wgsl::parse_str(shader.wgsl())
            .unwrap_or_else(|e| panic!("{} parses: {e}", shader.file()))
    }

    /// The value of the shader's `const name: u32` (or `i32`).
    pub fn constant(m: &naga::Module, name: &str) -> u32 {
        let (_, c) = m
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("the shader has no const {name}"));
        match m.global_expressions[c.init] {
            naga::Expression::Literal(naga::Literal::U32(v)) => v,
            naga::Expression::Literal(naga::Literal::I32(v)) => v as u32,
            ref e => panic!("const {name} is not a literal: {e:?}"),
        }
    }

    /// The size of the shader's struct `name` (bytes).
    pub fn struct_size(m: &naga::Module, name: &str) -> u32 {
        let mut layouter = naga::proc::Layouter::default();
        layouter.update(m.to_ctx()).unwrap();
        let (handle, _) = m
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("the shader has no struct {name}"));
        layouter[handle].size
    }

    /// The workgroup size of the shader's entry point `entry`.
    pub fn workgroup_size(m: &naga::Module, entry: &str) -> [u32; 3] {
        m.entry_points
            .iter()
            .find(|e| e.name == entry)
            .unwrap_or_else(|| panic!("the shader has no entry point {entry}"))
            .workgroup_size
    }
}

#[cfg(test)]
mod tests {
    use super::Shader;

    /// `shaders/` holds exactly the files `Shader` names (build.rs writes the IR of every
    /// file there), and each variant's source is its file's.
    #[test]
    fn every_shader_file_is_a_variant() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/shaders");
        let mut files: Vec<String> = std::fs::read_dir(dir)
            .expect("shaders/")
            .map(|e| {
                e.expect("an entry")
                    .file_name()
                    .to_string_lossy()
                    .into_owned()
            })
            .filter(|name| name.ends_with(".wgsl"))
            .collect();
        files.sort();
        let mut named: Vec<String> = Shader::ALL.iter().map(|s| s.file().to_owned()).collect();
        named.sort();
        assert_eq!(files, named);
        for shader in Shader::ALL {
            let text = std::fs::read_to_string(format!("{dir}/{}", shader.file())).unwrap();
            assert_eq!(shader.wgsl(), text, "{}", shader.file());
        }
    }
}

//! The crate's shaders as wgpu modules. Where wgpu has its WGSL front end (feature `gpu`:
//! native back ends, the browser's WebGPU) it gets the WGSL; the WebGL2 build (feature
//! `webgl2`) has none, and gets the naga IR that build.rs parsed and validated from the same
//! files when the crate was built.

use crate::compute::{DOUGLAS_WGSL, FRAGMENTS_WGSL};

use super::MESH_WGSL;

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

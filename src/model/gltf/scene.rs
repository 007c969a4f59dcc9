//! The scene graph: which nodes to load and where each one sits in the world.
//!
//! ```text
//!   world(node) = world(parent) · local(node)      local = matrix, or T · R · S
//! ```
//!
//! The roots are those of the default scene, else of the first scene; a file with no scene
//! uses its parentless nodes, and one with no nodes its meshes, each placed once at the origin.

use glam::{Mat4, Quat, Vec3, Vec4};
use gltf::json::{Node, Root};

use super::error::{LoadError, NodeProblem, TransformPart};

/// One mesh node of the scene with its world transform.
pub(super) struct Instance {
    /// The node, `None` for a mesh of a file without nodes.
    pub node: Option<usize>,
    pub mesh: usize,
    pub world: Mat4,
}

/// The mesh nodes of the scene to load, in depth-first order.
pub(super) fn scene_instances(root: &Root) -> Result<Vec<Instance>, LoadError> {
    match scene_roots(root)? {
        Some(roots) => walk(root, &roots),
        None => Ok((0..root.meshes.len())
            .map(|mesh| Instance {
                node: None,
                mesh,
                world: Mat4::IDENTITY,
            })
            .collect()),
    }
}

/// The root nodes of the scene to load, `None` when the file has no nodes at all.
fn scene_roots(root: &Root) -> Result<Option<Vec<usize>>, LoadError> {
    if let Some(scene) = root.scene {
        let Some(s) = root.scenes.get(scene.value()) else {
            return Err(LoadError::Scene {
                index: scene.value(),
                count: root.scenes.len(),
            });
        };
        Ok(Some(s.nodes.iter().map(|n| n.value()).collect()))
    } else if let Some(s) = root.scenes.first() {
        Ok(Some(s.nodes.iter().map(|n| n.value()).collect()))
    } else if !root.nodes.is_empty() {
        let mut is_child = vec![false; root.nodes.len()];
        for node in &root.nodes {
            for c in node.children.iter().flatten() {
                if let Some(flag) = is_child.get_mut(c.value()) {
                    *flag = true;
                }
            }
        }
        Ok(Some(
            (0..root.nodes.len()).filter(|&i| !is_child[i]).collect(),
        ))
    } else {
        Ok(None)
    }
}

/// Visits the trees under `roots` depth-first, composing transforms, and lists the nodes
/// that carry a mesh.
fn walk(root: &Root, roots: &[usize]) -> Result<Vec<Instance>, LoadError> {
    let mut instances = Vec::new();
    let mut visited = vec![false; root.nodes.len()];
    let mut stack: Vec<(usize, Mat4)> = roots.iter().rev().map(|&n| (n, Mat4::IDENTITY)).collect();
    while let Some((index, parent)) = stack.pop() {
        let Some(node) = root.nodes.get(index) else {
            return Err(LoadError::Node {
                index,
                reason: NodeProblem::Missing {
                    count: root.nodes.len(),
                },
            });
        };
        // glTF node graphs are trees; a cycle or a shared child would repeat forever or
        // duplicate geometry.
        if std::mem::replace(&mut visited[index], true) {
            return Err(LoadError::Node {
                index,
                reason: NodeProblem::Repeated,
            });
        }
        let world = parent * local_transform(node, index)?;
        if let Some(mesh) = node.mesh {
            if mesh.value() >= root.meshes.len() {
                return Err(LoadError::Node {
                    index,
                    reason: NodeProblem::MissingMesh {
                        mesh: mesh.value(),
                        count: root.meshes.len(),
                    },
                });
            }
            instances.push(Instance {
                node: Some(index),
                mesh: mesh.value(),
                world,
            });
        }
        for child in node.children.iter().flatten().rev() {
            stack.push((child.value(), world));
        }
    }
    Ok(instances)
}

/// The node's transform relative to its parent.
fn local_transform(node: &Node, index: usize) -> Result<Mat4, LoadError> {
    let bad = |part: TransformPart| LoadError::Node {
        index,
        reason: NodeProblem::BadTransform(part),
    };
    if let Some(m) = node.matrix {
        let m = Mat4::from_cols_array(&m);
        return if m.is_finite() {
            Ok(m)
        } else {
            Err(bad(TransformPart::Matrix))
        };
    }
    let t = Vec3::from_array(node.translation.unwrap_or([0.0; 3]));
    let s = Vec3::from_array(node.scale.unwrap_or([1.0; 3]));
    let r = Vec4::from_array(node.rotation.map_or([0.0, 0.0, 0.0, 1.0], |q| q.0));
    // Exporters write unit quaternions to 6 or so digits: renormalise, reject only garbage.
    let r = Quat::from_vec4(
        r.try_normalize()
            .ok_or_else(|| bad(TransformPart::Rotation))?,
    );
    if !t.is_finite() || !s.is_finite() {
        return Err(bad(TransformPart::TranslationOrScale));
    }
    Ok(Mat4::from_scale_rotation_translation(s, r, t))
}

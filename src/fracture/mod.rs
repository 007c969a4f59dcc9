//! Cutting a mesh into fragments.

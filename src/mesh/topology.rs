//! Cell-to-face addressing: [`CellFaces`], defined with the polyMesh format (it needs only
//! owner and neighbour), named here for the geometry and tracking code.

pub use crate::foam::mesh_io::CellFaces;

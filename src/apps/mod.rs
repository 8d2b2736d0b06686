//! The applications: each subcommand of `rarefoam` that is not the solver itself, built on the
//! formats (`crate::foam`), the mesh geometry (`crate::mesh`) and the engines.
//!
//! - [`block_mesh`]: `rarefoam blockMesh`, system/blockMeshDict to constant/polyMesh, identical to
//!   Debian's OpenFOAM v1912 blockMesh;
//! - [`check_mesh`]: `rarefoam checkMesh`, mesh statistics and quality as OpenFOAM's checkMesh
//!   reports them;
//! - [`foam_dictionary`]: `rarefoam foamDictionary`, a dictionary (expanded) or one entry of it,
//!   as OpenFOAM's `foamDictionary -expand` prints it;
//! - [`to_vtk`]: `rarefoam toVTK`, the time directories as legacy VTK files (cells with the volume
//!   fields, clouds with the parcel properties);
//! - [`dsmc_initialise`]: `rarefoam dsmcInitialise`, the start time filled with gas from
//!   system/dsmcInitialiseDict (or re-seeded from its fields with `--fromFields`).

pub mod block_mesh;
pub mod check_mesh;
pub mod dsmc_initialise;
pub mod foam_dictionary;
pub mod to_vtk;

//! Face order of cyclic patches as `polyTopoChange` leaves it after Debian's blockMesh
//! ("Detected cyclic patches; ordering boundary faces").

use super::spec::BlockMeshSpec;
use crate::foam::error::Result;
use crate::foam::mesh_io::PolyMesh;

pub fn order_cyclic_faces(_mesh: &mut PolyMesh, _spec: &BlockMeshSpec) -> Result<()> {
    Ok(())
}

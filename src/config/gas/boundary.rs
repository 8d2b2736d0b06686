//! The boundary data of the gas: the patch values of `boundaryT` and `boundaryU` in the start
//! time directory (dsmcFoam's fields), the temperature and velocity of every face of the `wall`
//! and `patch` patches. The engine (`src/dsmc/boundary.rs`) checks them against the mesh (a wall
//! may only slide) and resolves the inflow on them.

use crate::config::{Key, Kind, Section};
use crate::foam::error::{FoamError, Result};
use crate::foam::field_io::VolField;
use std::path::Path;

/// The patch-field type of a wall at rest: its velocity is zero and it needs no `value`.
pub const NO_SLIP: &str = "noSlip";

pub const TYPE: Key = Key::of(
    "type",
    Kind::Text,
    "",
    "the patch field's type: `noSlip` (a wall at rest, boundaryU) needs no `value`; the other \
     types are not read",
);
pub const VALUE: Key = Key::of(
    "value",
    Kind::Other("`uniform x` or `nonuniform List<..>` with one entry per face"),
    "",
    "the temperature (boundaryT, K, > 0) or velocity (boundaryU, m/s) of each face",
)
.optional("only with `type noSlip`");

pub const SECTIONS: &[Section] = &[Section {
    file: "<startTime>/boundaryT, <startTime>/boundaryU",
    path: "boundaryField/<patch>",
    doc: "The temperature and velocity of the faces of every `wall` and `patch` patch \
          (`dsmc/boundary.rs`): diffuse walls re-emit at them (a wall velocity may only be \
          tangential) and a free stream enters with them (docs/dsmc.md).",
    keys: &[TYPE, VALUE],
}];

/// One patch of a boundary field (`field`, read from `path`): the `n` faces' values, `ncomp`
/// per face (zero for `noSlip`). `groups` are the patch's groups (OpenFOAM's patch-field
/// selection).
pub fn patch_values(
    field: &VolField,
    path: &Path,
    patch: &str,
    groups: &[String],
    n: usize,
    ncomp: usize,
) -> Result<Vec<f64>> {
    let Some(pf) = field.patch_for(patch, groups) else {
        return Err(FoamError::file(
            path,
            format!("boundaryField has no entry for patch '{patch}'"),
        ));
    };
    if pf.patch_type() == Some(NO_SLIP) {
        return Ok(vec![0.0; n * ncomp]);
    }
    let Some(v) = pf.value() else {
        return Err(FoamError::file(
            path,
            format!(
                "patch '{patch}' (type {}): a 'value' is needed on wall and patch patches",
                pf.patch_type().unwrap_or("?")
            ),
        ));
    };
    if v.kind.n_comp() != ncomp {
        return Err(FoamError::file(
            path,
            format!("patch '{patch}': value has the wrong number of components"),
        ));
    }
    if let Some(m) = v.n_elements() {
        if m != n {
            return Err(FoamError::file(
                path,
                format!("patch '{patch}': {m} values for {n} faces"),
            ));
        }
    }
    Ok(v.expand(n))
}

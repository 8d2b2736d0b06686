//! `subModels { injectionModels { <name> { type ...; ... } } }`: the injectors (`manualInjection`
//! from a positions file, `regionFill` at a number density or volume fraction).

use super::distribution::{read_size_distribution, SizeDistribution};
use super::region::{read_region, Region};
use super::{loc_of, Reader, FILE};
use crate::config::{Key, Kind, Rule, Section};
use crate::foam::mesh_io::Vec3;
use crate::foam::{Dict, EntryKind, FoamError, Result, ValueKind};
use crate::keyword_enum;
use std::path::{Path, PathBuf};

keyword_enum! {
    /// An injector's `type`.
    pub enum InjectionModel {
        /// One parcel at each point of the positions file.
        ManualInjection = "manualInjection",
        /// Random positions in a region at a number density or volume fraction.
        RegionFill = "regionFill",
    }
}

keyword_enum! {
    /// `parcelBasisType`: how many grains a parcel stands for.
    pub enum ParcelBasis {
        /// `nParticle` grains per parcel.
        Fixed = "fixed",
    }
}

pub const INJECTOR_TYPE: Key = Key::choice::<InjectionModel>("type", "the injection model");

pub const PARCEL_BASIS_TYPE: Key =
    Key::choice::<ParcelBasis>("parcelBasisType", "what a parcel stands for");

pub const N_PARTICLE: Key = Key::positive("nParticle", "1", "nParticle (grains per parcel)");

pub const SOI: Key = Key::scalar("SOI", Rule::NonNegative, "s", "the start of injection");

pub const U0: Key = Key::of("U0", Kind::Vector, "m/s", "the initial velocity");

pub const MASS_TOTAL: Key = Key::of(
    "massTotal",
    Kind::Other("a number"),
    "kg",
    "the injected mass (not used: parcelBasisType fixed counts grains)",
)
.optional("nothing");

pub const SIZE_DISTRIBUTION: Key =
    Key::of("sizeDistribution", Kind::Dict, "", "the grain diameters");

pub const POSITIONS_FILE: Key = Key::of(
    "positionsFile",
    Kind::Text,
    "",
    "the file of points (x y z), in constant/",
)
.optional("required by manualInjection");

pub const IGNORE_OUT_OF_BOUNDS: Key = Key::of(
    "ignoreOutOfBounds",
    Kind::Switch,
    "",
    "drop the points outside the mesh instead of failing",
)
.optional("false");

pub const REGION: Key =
    Key::of("region", Kind::Dict, "", "the region to fill").optional("required by regionFill");

pub const NUMBER_DENSITY: Key = Key::positive("numberDensity", "1/m3", "the grain number density")
    .optional("give exactly one of numberDensity and volumeFraction (regionFill)");

pub const VOLUME_FRACTION: Key = Key::positive("volumeFraction", "1", "the solid volume fraction")
    .optional("give exactly one of numberDensity and volumeFraction (regionFill); below 1");

pub(super) const INJECTOR: &str = "subModels/injectionModels/<injector>";

pub const SECTIONS: &[Section] = &[Section {
    file: FILE,
    path: INJECTOR,
    doc: "An injector (`solid/cloud.rs`): its parcels come at the first step whose end is past \
              SOI and move for the part of that step after SOI.",
    keys: &[
        INJECTOR_TYPE,
        PARCEL_BASIS_TYPE,
        N_PARTICLE,
        SOI,
        U0,
        MASS_TOTAL,
        SIZE_DISTRIBUTION,
        POSITIONS_FILE,
        IGNORE_OUT_OF_BOUNDS,
        REGION,
        NUMBER_DENSITY,
        VOLUME_FRACTION,
    ],
}];

/// How many grains a region fill puts in.
#[derive(Clone, Copy, Debug)]
pub enum FillAmount {
    /// Grains per m3.
    NumberDensity(f64),
    /// Solid volume fraction.
    VolumeFraction(f64),
}

#[derive(Clone, Debug)]
pub enum InjectionKind {
    /// `manualInjection`: one parcel at each point of the positions file.
    Manual {
        file: PathBuf,
        positions: Vec<Vec3>,
        /// OpenFOAM's `ignoreOutOfBounds`: drop the points outside the mesh instead of failing.
        ignore_out_of_bounds: bool,
        /// Line of the file where the list of points opens (for messages).
        list_line: u32,
    },
    /// `regionFill`: random positions in a region at a number density or volume fraction.
    Region { region: Region, amount: FillAmount },
}

#[derive(Clone, Debug)]
pub struct Injection {
    pub name: String,
    pub kind: InjectionKind,
    /// Start of injection, s.
    pub soi: f64,
    /// Grains per parcel (`parcelBasisType fixed`).
    pub n_particle: f64,
    pub u0: Vec3,
    pub size: SizeDistribution,
}

impl Reader<'_> {
    /// `injectionModels`: one named dictionary per injector.
    pub(super) fn read_injections(&self, im: &Dict) -> Result<Vec<Injection>> {
        let mut injections = Vec::new();
        for e in &im.entries {
            let EntryKind::Dict(d) = &e.kind else {
                return Err(FoamError::at_key(
                    &e.key_loc,
                    &e.key,
                    "expected an injector dictionary { type ...; }",
                ));
            };
            injections.push(self.read_injection(&e.key, d)?);
        }
        Ok(injections)
    }

    pub(super) fn read_injection(&self, name: &str, d: &Dict) -> Result<Injection> {
        let model = INJECTOR_TYPE.choice_of::<InjectionModel>(d)?;
        PARCEL_BASIS_TYPE.choice_of::<ParcelBasis>(d)?;
        let n_particle = N_PARTICLE.number(d)?;
        let soi: f64 = SOI.value(d)?;
        if soi.is_nan() || soi < 0.0 {
            return Err(FoamError::at_key(
                &loc_of(d, &SOI)?,
                SOI.name,
                format!("the start of injection cannot be negative, found {soi}"),
            ));
        }
        let u0 = U0.vector(d)?;
        let size = read_size_distribution(SIZE_DISTRIBUTION.dict(d)?)?;
        let kind = match model {
            InjectionModel::ManualInjection => self.read_manual(d)?,
            InjectionModel::RegionFill => InjectionKind::Region {
                region: read_region(REGION.dict(d)?, self.mesh)?,
                amount: read_fill_amount(d)?,
            },
        };
        Ok(Injection {
            name: name.to_string(),
            kind,
            soi,
            n_particle,
            u0,
            size,
        })
    }

    /// `manualInjection`: the points of the positions file.
    pub(super) fn read_manual(&self, d: &Dict) -> Result<InjectionKind> {
        let file: String = POSITIONS_FILE.value(d)?;
        let path = self.constant.join(&file);
        let pd = read_list_file(&path)?;
        let vals: Vec<_> = pd
            .entries
            .iter()
            .filter(|e| e.key.is_empty())
            .filter_map(|e| match &e.kind {
                EntryKind::Value(v) => Some(v),
                _ => None,
            })
            .flatten()
            .collect();
        let list = match vals.as_slice() {
            [one] => *one,
            _ => {
                return Err(FoamError::file(
                    &path,
                    "expected one list of points (x y z) after the FoamFile header",
                ))
            }
        };
        let positions = match &list.kind {
            ValueKind::Scalars(s) if s.is_empty() => Vec::new(),
            _ => list
                .as_vector_list()?
                .into_iter()
                .map(|p| Vec3::new(p[0], p[1], p[2]))
                .collect(),
        };
        let ignore_out_of_bounds = IGNORE_OUT_OF_BOUNDS.opt_value::<bool>(d)?.unwrap_or(false);
        Ok(InjectionKind::Manual {
            file: path,
            positions,
            ignore_out_of_bounds,
            list_line: list.loc.line,
        })
    }
}

/// `numberDensity` or `volumeFraction` of a region fill (exactly one).
pub(super) fn read_fill_amount(d: &Dict) -> Result<FillAmount> {
    match (NUMBER_DENSITY.is_in(d), VOLUME_FRACTION.is_in(d)) {
        (true, false) => Ok(FillAmount::NumberDensity(NUMBER_DENSITY.number(d)?)),
        (false, true) => {
            let a = VOLUME_FRACTION.number(d)?;
            if a >= 1.0 {
                return Err(FoamError::at_key(
                    &loc_of(d, &VOLUME_FRACTION)?,
                    VOLUME_FRACTION.name,
                    format!("a volume fraction must be below 1, found {a}"),
                ));
            }
            Ok(FillAmount::VolumeFraction(a))
        }
        _ => Err(FoamError::at_key(
            &d.loc,
            NUMBER_DENSITY.name,
            "give exactly one of 'numberDensity' (grains per m3) and 'volumeFraction'",
        )),
    }
}

/// Read a file holding one list after its header. OpenFOAM's `IOField` stops reading at the end
/// of the list, so text after it is ignored (Debian's MPPICFoam `column` tutorial positions file
/// ends with a malformed comment, `/ ***...*** //`): when the whole file does not parse, it is
/// parsed again up to the last `)`.
pub(super) fn read_list_file(path: &Path) -> Result<Dict> {
    match Dict::read(path) {
        Ok(d) => Ok(d),
        Err(first) => {
            let text = match std::fs::read(path) {
                Ok(b) => b,
                Err(_) => return Err(first),
            };
            let Ok(text) = String::from_utf8(text) else {
                return Err(first);
            };
            match text.rfind(')') {
                Some(end) => Dict::parse_str(&text[..=end], path).map_err(|_| first),
                None => Err(first),
            }
        }
    }
}

//! Geometry and topology of a polyMesh: face and cell centres, volumes, point location and particle
//! tracking.

pub mod axisym;
pub mod boundary;
pub mod generate;
pub mod geometry;
pub mod locate;
pub mod topology;
pub mod track;

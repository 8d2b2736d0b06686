pub mod collision;
pub mod species;

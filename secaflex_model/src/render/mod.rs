//! What the analyses look like: SVG plots ([`plot`]), text tables ([`text`]) and the files
//! control design tools read ([`export`]).

pub mod export;
pub mod plot;
pub mod text;

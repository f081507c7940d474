//! What the analyses look like: SVG plots ([`plot`]) and text tables ([`text`]).

pub mod plot;
pub mod text;

pub mod albedo;
pub mod bench;
pub mod check;
pub mod eval;
pub mod list;
pub mod sample;
pub mod synth;
pub mod tabulate;

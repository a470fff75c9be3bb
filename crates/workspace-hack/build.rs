//! No build step: the build-dependencies unify the features of the host's syn (see Cargo.toml).
fn main() {}

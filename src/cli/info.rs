//! `otg-servo info`: what this build contains.

pub fn run() -> anyhow::Result<()> {
    println!("otg-servo {}", env!("CARGO_PKG_VERSION"));
    println!("feature vision: {}", cfg!(feature = "vision"));
    println!("feature camera: {}", cfg!(feature = "camera"));
    Ok(())
}

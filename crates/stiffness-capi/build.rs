//! Gives the shared library the name it is installed under as its SONAME on
//! Linux (`cargo xtask capi` installs `libstiffness_capi.so` as
//! `libstiffness.so`), so that programs linked against the installed file
//! record `libstiffness.so` and find it by that name.

fn main() {
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() == Ok("linux") {
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libstiffness.so");
    }
}

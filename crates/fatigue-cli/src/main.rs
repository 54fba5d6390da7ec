//! The `fatigue-usd` binary for Rust-side use (tests, development): it embeds Python to
//! reach pxr. Users get the same command tree from the wheel's console script.

fn main() {
    let code = fatigue_cli::run(std::env::args().collect());
    std::process::exit(code);
}

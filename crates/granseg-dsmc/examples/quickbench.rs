#![allow(clippy::needless_range_loop)]
fn main() {
    let n: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(200_000);
    let th: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let r = granseg_dsmc::bench::run(n, th, 100, 300, 1).unwrap();
    println!("{r:?}");
}

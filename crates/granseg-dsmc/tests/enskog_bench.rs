//! Cost of the Enskog collision step against the Boltzmann one, per collision,
//! on the issue-3 benchmark problem (one thread). Ignored: run with
//! `cargo test -p granseg-dsmc --release --test enskog_bench -- --ignored --nocapture`.

#[test]
#[ignore]
fn enskog_vs_boltzmann_collisions_per_cpu_second() {
    let n = 200_000;
    let b = granseg_dsmc::bench::run(n, 1, 50, 200, 1).unwrap();
    println!(
        "Boltzmann: {:.3e} collisions per CPU-s, {:.3e} moves per CPU-s, acceptance {:.3}",
        b.collisions_per_cpu_s, b.moves_per_cpu_s, b.acceptance
    );
    for phi in [1e-4, 0.1, 0.2] {
        let e = granseg_dsmc::enskog::bench_run(n, phi, 50, 200, 1).unwrap();
        println!(
            "Enskog phi = {phi}: {:.3e} collisions per CPU-s, {:.3e} moves per CPU-s, acceptance {:.3}; Boltzmann/Enskog cost per collision {:.2}",
            e.collisions_per_cpu_s,
            e.moves_per_cpu_s,
            e.acceptance,
            b.collisions_per_cpu_s / e.collisions_per_cpu_s
        );
    }
}

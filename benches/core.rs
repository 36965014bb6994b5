//! Speed figures of the core: `cargo bench` prints decode, clustering, live and render figures.
//!
//! The suite and its reproducible inputs live in the core (`sonarmap_bench`) so that the page's
//! `bench.html` measures the same work in the browser. No timing is asserted anywhere.
//! `cargo test --all-targets` also builds this file and runs it without `--bench`: it then only
//! checks that it starts.

use std::time::Instant;

fn main() {
    if !std::env::args().any(|a| a == "--bench") {
        println!("core benchmarks: run them with `cargo bench` (skipped under cargo test)");
        return;
    }
    println!("sonarmap core benchmarks, native (medians; compare ratios within one run)\n");
    let t0 = Instant::now();
    let now_ms = move || t0.elapsed().as_secs_f64() * 1e3;
    sonarmap_bench::run(&now_ms, sonarmap_bench::Size::Full, &mut |line| println!("{line}"));
    cli_end_to_end();
}

/// The path users can time themselves: `sonarmap analyze points.csv --method linkage --all` on
/// a file of a million `x,y` points (reading, clustering and writing the CSV), the real binary.
fn cli_end_to_end() {
    use std::fmt::Write;
    let points = sonarmap_bench::accumulated(1_000_000, 11);
    let mut text = String::from("x,y\n");
    for p in &points {
        let _ = writeln!(text, "{:.2},{:.2}", p.pos().x, p.pos().y);
    }
    let dir = std::env::temp_dir().join(format!("sonarmap-bench-{}", std::process::id()));
    let file = dir.join("points.csv");
    if std::fs::create_dir_all(&dir).and_then(|()| std::fs::write(&file, &text)).is_err() {
        println!("analyze (CLI): could not write {}", file.display());
        return;
    }
    let mut times: Vec<f64> = (0..3)
        .filter_map(|_| {
            let t = Instant::now();
            let out = std::process::Command::new(env!("CARGO_BIN_EXE_sonarmap"))
                .args(["analyze", &file.to_string_lossy(), "--method", "linkage", "--all", "--min-weight", "3"])
                .output()
                .ok()?;
            out.status.success().then(|| t.elapsed().as_secs_f64() * 1e3)
        })
        .collect();
    times.sort_by(f64::total_cmp);
    match times.get(times.len() / 2) {
        Some(t) => println!(
            "analyze (CLI, read + cluster + write)  1,000,000 x,y points ({:.1} MB)  --method linkage --all: {t:.0} ms",
            text.len() as f64 / 1e6
        ),
        None => println!("analyze (CLI): the run failed"),
    }
    let _ = std::fs::remove_dir_all(&dir);
}

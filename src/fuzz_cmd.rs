//! `ekf-slam fuzz`: arguments and the command (the fuzzer itself is `ekf_slam::fuzz`).

use anyhow::{bail, Result};
use clap::Args;

use ekf_slam::fuzz::{self, Mode};

/// `ekf-slam fuzz`.
#[derive(Debug, Args)]
pub struct FuzzArgs {
    /// Number of inputs.
    #[arg(long, default_value_t = 100_000)]
    pub inputs: u64,
    /// Seed: the same seed and input count give the same inputs and counts.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Which inputs: `structured`, `bytes` or `both` (each input either).
    #[arg(long, default_value = "both", value_parser = parse_mode)]
    pub mode: Mode,
    /// Print only the JSON object of the counts on stdout.
    #[arg(long)]
    pub json: bool,
}

fn parse_mode(s: &str) -> Result<Mode, String> {
    match s {
        "structured" => Ok(Mode::Structured),
        "bytes" => Ok(Mode::Bytes),
        "both" => Ok(Mode::Both),
        _ => Err("expected structured, bytes or both".into()),
    }
}

/// Runs the fuzzer; fails (exit status 1) when any input panicked or broke an invariant.
pub fn fuzz(args: FuzzArgs) -> Result<()> {
    let started = std::time::Instant::now();
    let t = fuzz::run(args.inputs, args.seed, args.mode);
    let elapsed_s = started.elapsed().as_secs_f64();
    if args.json {
        let mut v = serde_json::to_value(&t)?;
        v["seed"] = args.seed.into();
        v["mode"] = serde_json::to_value(args.mode)?;
        v["decoded"] = t.decoded().into();
        v["elapsed_s"] = elapsed_s.into();
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "{} inputs (seed {}, {:?}) in {elapsed_s:.1} s: {} byte-level decoded of {}; \
             panics {}, nan {}, asymmetric {}, negative variance {}, unbounded {}",
            t.inputs,
            args.seed,
            args.mode,
            t.decoded(),
            t.bytes.values().map(|[m, _]| m).sum::<u64>(),
            t.panics,
            t.nan,
            t.asymmetric,
            t.negative_variance,
            t.unbounded
        );
        for (title, map) in [
            ("fed", &t.fed),
            ("rejected", &t.rejected),
            ("accepted", &t.accepted),
            ("warnings", &t.warnings),
        ] {
            println!("{title}:");
            for (k, n) in map {
                println!("  {k:<32} {n}");
            }
        }
        for (i, kind, mode, what) in &t.failures {
            println!("failure at input {i} ({kind}, {mode}): {what}");
        }
    }
    if t.failures_total() > 0 {
        bail!("{} inputs failed", t.failures_total());
    }
    Ok(())
}

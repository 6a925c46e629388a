//! `ekf-slam run SCENARIO --inputs FILE`: the estimator inputs of one simulated run (and
//! the truth to score against) as plain text, so that another SLAM implementation — the
//! MRPT driver of `scripts/bench/mrpt/` — can run on exactly the data our filter saw
//! without linking to this project. Whitespace-separated fields, one record per line,
//! `#` starts a comment; angles in radians, lengths in metres:
//!
//! ```text
//! ekf-slam-inputs 1
//! odometry_std <σ_v m/s> <σ_ω rad/s>        the filter's motion noise
//! sensor_std <σ_range m> <σ_bearing rad>    the filter's observation noise
//! sensor_range <min m> <max m> <fov rad>
//! initial <x> <y> <θ>                       true and told to the filter
//! landmark <id> <x> <y>                     truth, one line per landmark
//! step <k> <time_s> <dt_s> <v> <ω> <ds> <dθ> <true x> <true y> <true θ>
//! obs <id> <range> <bearing>                the detections of step k's scan (id −1: none)
//! ```
//!
//! `ekf-slam run --estimate FILE` writes the final estimate in the same style, as other
//! implementations' drivers do, so one script compares them:
//!
//! ```text
//! pose <x> <y> <θ>
//! landmark <truth id> <x> <y>               one line per mapped landmark (id −1: spurious)
//! ```
//!
//! `ds` and `dθ` are the measured odometry `v·dt`, `ω·dt`; with the Euler motion of the
//! `pythonrobotics` scenario the pose increment in the robot frame is `(ds, 0, dθ)`.
//! Every number is printed with Rust's shortest round-trip formatting, so a reader gets
//! the same `f64` back.

use std::io::{self, Write};

use sim_node::{SimStep, TrueLandmark};

use crate::runner::MethodRun;
use crate::scenario::Scenario;

/// First line of the file: format name and version.
pub const MAGIC: &str = "ekf-slam-inputs 1";

/// Writes the header: noise, sensor, initial pose and true landmarks.
pub fn write_header(
    w: &mut dyn Write,
    scenario: &Scenario,
    initial_pose: [f64; 3],
    truth: &[TrueLandmark],
) -> io::Result<()> {
    let f = &scenario.filter;
    let s = &scenario.simulation.sensor;
    writeln!(w, "{MAGIC}")?;
    writeln!(w, "# scenario {}", scenario.name)?;
    writeln!(
        w,
        "odometry_std {} {}",
        f.motion_noise_std.v_mps, f.motion_noise_std.omega_radps
    )?;
    writeln!(
        w,
        "sensor_std {} {}",
        f.observation_noise_std.range_m, f.observation_noise_std.bearing_rad
    )?;
    writeln!(
        w,
        "sensor_range {} {} {}",
        s.min_range_m, s.max_range_m, s.fov_rad
    )?;
    let [x, y, th] = initial_pose;
    writeln!(w, "initial {x} {y} {th}")?;
    for l in truth {
        writeln!(w, "landmark {} {} {}", l.id, l.x_m, l.y_m)?;
    }
    Ok(())
}

/// Writes simulator step `k` (0-based): its odometry, true pose and scan.
pub fn write_step(w: &mut dyn Write, k: usize, step: &SimStep) -> io::Result<()> {
    let o = &step.odometry;
    let [x, y, th] = step.truth.pose;
    writeln!(
        w,
        "step {k} {} {} {} {} {} {} {x} {y} {th}",
        step.time_s, o.dt_s, o.v_mps, o.omega_radps, o.ds_m, o.dtheta_rad
    )?;
    for d in step.scan.iter().flat_map(|s| &s.detections) {
        let id = d.id.map_or(-1, i64::from);
        writeln!(w, "obs {id} {} {}", d.range_m, d.bearing_rad)?;
    }
    Ok(())
}

/// Writes an estimator's final pose and map.
pub fn write_estimate(w: &mut dyn Write, run: &MethodRun) -> io::Result<()> {
    if let Some(last) = run.steps.last() {
        let [x, y, th] = last.estimated_pose;
        writeln!(w, "pose {x} {y} {th}")?;
    }
    for l in &run.final_map {
        let id = l.truth_id.map_or(-1, i64::from);
        writeln!(w, "landmark {id} {} {}", l.estimate.x_m, l.estimate.y_m)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_file_holds_every_input_of_the_run_and_round_trips_the_numbers() {
        let scenario = Scenario::load_arg("pythonrobotics").unwrap();
        let mut sim = sim_node::Simulator::new(&scenario.simulation, 7).unwrap();
        let mut buf = Vec::new();
        write_header(&mut buf, &scenario, sim.initial_pose(), sim.landmarks()).unwrap();
        let mut steps = Vec::new();
        let mut k = 0;
        while let Some(step) = sim.step() {
            write_step(&mut buf, k, &step).unwrap();
            steps.push(step);
            k += 1;
        }
        let text = String::from_utf8(buf).unwrap();
        let mut lines = text.lines().filter(|l| !l.starts_with('#'));
        assert_eq!(lines.next(), Some(MAGIC));
        let records: Vec<Vec<&str>> = lines.map(|l| l.split(' ').collect()).collect();
        let count = |tag: &str| records.iter().filter(|r| r[0] == tag).count();
        assert_eq!(count("landmark"), scenario.simulation.landmarks.len());
        assert_eq!(count("step"), steps.len());
        let detections: usize = steps
            .iter()
            .map(|s| s.scan.as_ref().map_or(0, |s| s.detections.len()))
            .sum();
        assert!(detections > 0);
        assert_eq!(count("obs"), detections);

        // Read back the last step and its detections: bit-identical numbers.
        let last = steps.last().unwrap();
        let at = records.iter().rposition(|r| r[0] == "step").unwrap();
        let num = |s: &str| s.parse::<f64>().unwrap();
        let r = &records[at];
        assert_eq!(r[1].parse::<usize>().unwrap(), steps.len() - 1);
        assert_eq!(num(r[4]).to_bits(), last.odometry.v_mps.to_bits());
        assert_eq!(num(r[5]).to_bits(), last.odometry.omega_radps.to_bits());
        assert_eq!(num(r[10]).to_bits(), last.truth.pose[2].to_bits());
        let scan = &last.scan.as_ref().unwrap().detections;
        for (d, r) in scan.iter().zip(&records[at + 1..]) {
            assert_eq!(r[0], "obs");
            assert_eq!(r[1].parse::<i64>().unwrap(), i64::from(d.id.unwrap()));
            assert_eq!(num(r[2]).to_bits(), d.range_m.to_bits());
            assert_eq!(num(r[3]).to_bits(), d.bearing_rad.to_bits());
        }
        assert_eq!(records.len(), at + 1 + scan.len());
    }

    #[test]
    fn the_estimate_file_has_the_final_pose_and_every_mapped_landmark() {
        let scenario = Scenario::load_arg("pythonrobotics").unwrap();
        let run = crate::runner::run(&scenario, 3).unwrap();
        let ekf = run.method(crate::runner::Method::EkfSlam);
        let mut buf = Vec::new();
        write_estimate(&mut buf, ekf).unwrap();
        let text = String::from_utf8(buf).unwrap();
        let lines: Vec<Vec<&str>> = text.lines().map(|l| l.split(' ').collect()).collect();
        let pose = ekf.steps.last().unwrap().estimated_pose;
        assert_eq!(lines[0][0], "pose");
        assert_eq!(
            lines[0][1].parse::<f64>().unwrap().to_bits(),
            pose[0].to_bits()
        );
        assert_eq!(lines.len(), 1 + ekf.final_map.len());
        assert!(ekf.final_map.len() > 10);
        for (l, m) in lines[1..].iter().zip(&ekf.final_map) {
            assert_eq!(l[0], "landmark");
            assert_eq!(l[1].parse::<i64>().unwrap(), i64::from(m.truth_id.unwrap()));
            assert_eq!(
                l[2].parse::<f64>().unwrap().to_bits(),
                m.estimate.x_m.to_bits()
            );
        }
    }
}

//! `ekf-slam demo --web`: the demo behind the lab page. The simulator starts paused and
//! the page plays, pauses and steps it; the page can also start the run again with another
//! seed. A restart stops every node of the run, replaces the view's DDS node by a fresh
//! one (nothing of the old run can reach the new frames) and starts the nodes again with
//! the new seed, paused at t = 0; the frames carry a run ID, so the page starts afresh.
//! Each run is the offline run of that seed (`ekf-slam run SCENARIO --seed S`), step by
//! step, because the demo's runs are ([`super::run_demo`]).
//!
//! The page stays up after a run until Ctrl-C; a new seed then starts another run.

use std::time::Duration;

use tokio::sync::mpsc;

use super::cli::{end_progress, finish, progress_printer};
use super::{run_demo, DemoArgs, DemoConfig, DemoError};
use crate::web::bridge::{BridgeConfig, Topics};
use crate::web::frame::RunInfo;
use crate::web::{signal_after, signal_counter, WebView};

/// Seeds the pages asked for that the demo has not taken yet.
const RESTART_QUEUE: usize = 8;

/// What the demo's view attaches to: the default topics, `/sim_node`, the run's step length
/// and step count, a simulator that starts paused, run `run_id` of seed `cfg.seed`, and
/// where a page's new seed goes.
fn bridge_config(
    cfg: &DemoConfig,
    run_id: u64,
    restart: mpsc::Sender<u64>,
) -> anyhow::Result<BridgeConfig> {
    let sim = sim_node::Simulator::new(&cfg.node_scenario.simulation, cfg.seed)
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(BridgeConfig {
        topics: Topics::in_namespace("/"),
        sim_node: "/sim_node".into(),
        dt_s: Some(cfg.node_scenario.simulation.dt_s),
        total_steps: Some(sim.total_steps()),
        sensor_range_m: Some(cfg.node_scenario.simulation.sensor.max_range_m),
        start_paused: Some(cfg.start_paused),
        source: format!(
            "ekf-slam demo {} (seed {}), domain {} (loopback only)",
            cfg.scenario.name, cfg.seed, cfg.domain_id
        ),
        run: Some((
            RunInfo {
                id: run_id,
                seed: cfg.seed,
            },
            restart,
        )),
    })
}

/// The newest of the seeds waiting in `rx` after `first`.
fn latest_seed(first: u64, rx: &mut mpsc::Receiver<u64>) -> u64 {
    let mut seed = first;
    while let Ok(s) = rx.try_recv() {
        seed = s;
    }
    seed
}

/// How one run of the loop ended.
enum RunEnd {
    /// A page asked for this seed.
    Restart(u64),
    /// Ctrl-C.
    Signal,
}

/// Runs the demo behind the page, again for every seed a page asks for, until Ctrl-C.
pub(super) fn main(
    mut cfg: DemoConfig,
    args: &DemoArgs,
    runtime: &tokio::runtime::Runtime,
) -> anyhow::Result<()> {
    // The page walks through the run from its start, at the user's pace.
    cfg.start_paused = true;
    cfg.extra_subscribers = 1;
    cfg.timeout = Duration::from_secs(7 * 24 * 3600);
    let on_progress = progress_printer(args.quiet);
    runtime.block_on(async {
        let signals = signal_counter()?;
        let (restart_tx, mut restart_rx) = mpsc::channel::<u64>(RESTART_QUEUE);
        let mut run_id = 1;
        let settings = ros_runtime::ContextSettings::localhost(cfg.domain_id);
        let mut view = WebView::start(
            args.port,
            settings,
            bridge_config(&cfg, run_id, restart_tx.clone())?,
        )
        .await?;
        eprintln!(
            "ekf-slam demo: the lab view is at {} — the simulator waits for the page's Play or \
             Step",
            view.url
        );
        loop {
            let seen = *signals.borrow();
            let mut asked = None;
            let stop = async {
                tokio::select! {
                    _ = signal_after(signals.clone(), seen) => {}
                    Some(seed) = restart_rx.recv() => asked = Some(seed),
                }
            };
            let outcome = run_demo(&cfg, &on_progress, stop).await;
            end_progress(args.quiet);
            let end = match (outcome, asked) {
                (Err(DemoError::Interrupted), Some(seed)) => RunEnd::Restart(seed),
                (Err(e), _) => {
                    let _ = view.stop().await;
                    return Err(e.into());
                }
                (Ok(outcome), _) => {
                    finish(args, &cfg, &outcome)?;
                    eprintln!(
                        "ekf-slam demo: the run is over; the lab view stays at {} until Ctrl-C \
                         (or a new seed from the page)",
                        view.url
                    );
                    let seen = *signals.borrow();
                    tokio::select! {
                        _ = signal_after(signals.clone(), seen) => RunEnd::Signal,
                        Some(seed) = restart_rx.recv() => RunEnd::Restart(seed),
                    }
                }
            };
            let RunEnd::Restart(seed) = end else {
                return view.stop().await;
            };
            cfg.seed = latest_seed(seed, &mut restart_rx);
            run_id += 1;
            if cfg.record.take().is_some() && !args.quiet {
                eprintln!(
                    "ekf-slam demo: the bag holds the first run only; not recording the next"
                );
            }
            eprintln!(
                "ekf-slam demo: restarting {} with seed {} (run {run_id})",
                cfg.scenario.name, cfg.seed
            );
            view = view
                .restart_bridge(bridge_config(&cfg, run_id, restart_tx.clone())?)
                .await?;
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_newest_waiting_seed_wins() {
        let (tx, mut rx) = mpsc::channel(4);
        assert_eq!(latest_seed(3, &mut rx), 3);
        tx.try_send(4).unwrap();
        tx.try_send(9).unwrap();
        assert_eq!(latest_seed(3, &mut rx), 9);
        assert!(rx.try_recv().is_err());
    }

    #[test]
    fn the_views_frames_name_the_run_and_its_seed() {
        let mut cfg = DemoConfig::new("lab_yard", 77).unwrap();
        cfg.seed = 42;
        cfg.start_paused = true;
        let (tx, mut rx) = mpsc::channel(1);
        let b = bridge_config(&cfg, 3, tx).unwrap();
        let (run, restart) = b.run.as_ref().unwrap();
        assert_eq!(*run, RunInfo { id: 3, seed: 42 });
        assert!(b.source.contains("seed 42"), "{}", b.source);
        assert_eq!(b.start_paused, Some(true));
        restart.try_send(5).unwrap();
        assert_eq!(rx.try_recv().unwrap(), 5);
    }
}

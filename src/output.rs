//! The files of `ekf-slam run`: per-step CSV, Monte Carlo CSV, SVG figures, the JSON
//! report.
//!
//! In the output directory (default `out/<scenario>`):
//!
//! | file | content |
//! |---|---|
//! | `report.json` | the [`RunReport`] object printed by `--json` |
//! | `steps_ekf_slam.csv`, `steps_odometry_only.csv` | per-step rows of the first run (seed `seed`) |
//! | `monte_carlo_ekf_slam.csv`, `monte_carlo_odometry_only.csv` | per-step averages over the runs, with the NEES band |
//! | `map.svg` | map of the first run: truth, estimates, 95 % ellipses, paths |
//! | `errors_ekf_slam.svg`, `errors_odometry_only.svg` | x, y, θ errors of the first run with ±3σ |
//! | `nees.svg` | run-averaged NEES with the χ² 95 % band for the number of runs |
//! | `error_sigma.svg` | run-averaged position error and reported σ |

use std::path::{Path, PathBuf};

use crate::monte_carlo::MonteCarlo;
use crate::plot::{self, PlotError};
use crate::report::{self, RunReport};
use crate::runner::Method;

/// Why the output files could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file or directory could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A figure could not be drawn.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// Writes `contents` to `path`, naming the path on failure.
pub fn write_file(path: &Path, contents: &str) -> Result<(), OutputError> {
    std::fs::write(path, contents).map_err(|source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Creates `dir` and its parents.
pub fn create_dir(dir: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|source| OutputError::Io {
        path: dir.to_path_buf(),
        source,
    })
}

/// The title suffix describing the runs, e.g. `seed 7` or `50 runs, seeds 7…56`.
pub fn runs_label(mc: &MonteCarlo) -> String {
    if mc.runs == 1 {
        format!("seed {}", mc.base_seed)
    } else {
        format!(
            "{} runs, seeds {}…{}",
            mc.runs,
            mc.base_seed,
            mc.base_seed + mc.runs as u64 - 1
        )
    }
}

/// Writes the figures of a Monte Carlo into `dir` with names `<prefix><figure>.svg`;
/// returns the paths in the order map, errors (EKF-SLAM, then odometry-only if
/// `baseline_errors`), NEES, error/σ.
pub fn write_figures(
    dir: &Path,
    prefix: &str,
    mc: &MonteCarlo,
    baseline_errors: bool,
) -> Result<Vec<PathBuf>, OutputError> {
    let first = &mc.first_run;
    let name = &mc.scenario;
    let mut figures: Vec<(String, String)> = vec![(
        "map".into(),
        plot::map_svg(first, &format!("{name}: map (seed {})", first.seed))?,
    )];
    for m in Method::ALL {
        if m == Method::OdometryOnly && !baseline_errors {
            continue;
        }
        figures.push((
            format!("errors_{}", m.as_str()),
            plot::errors_svg(
                first.method(m),
                &format!(
                    "{name}: {} errors with ±3σ (seed {})",
                    m.label(),
                    first.seed
                ),
            )?,
        ));
    }
    figures.push((
        "nees".into(),
        plot::nees_svg(
            mc,
            &format!("{name}: average pose NEES ({})", runs_label(mc)),
        )?,
    ));
    figures.push((
        "error_sigma".into(),
        plot::error_sigma_svg(
            mc,
            &format!("{name}: mean position error and σ ({})", runs_label(mc)),
        )?,
    ));
    let mut paths = Vec::new();
    for (fig, svg) in figures {
        let path = dir.join(format!("{prefix}{fig}.svg"));
        write_file(&path, &svg)?;
        paths.push(path);
    }
    Ok(paths)
}

/// Writes every file of a run into `dir` (created if needed); returns their paths.
pub fn write_run_files(dir: &Path, mc: &MonteCarlo) -> Result<Vec<PathBuf>, OutputError> {
    create_dir(dir)?;
    let mut paths = Vec::new();
    let mut put = |name: String, text: String| -> Result<(), OutputError> {
        let path = dir.join(name);
        write_file(&path, &text)?;
        paths.push(path);
        Ok(())
    };
    put(
        "report.json".into(),
        RunReport::from_monte_carlo(mc).to_json() + "\n",
    )?;
    for m in Method::ALL {
        put(
            format!("steps_{}.csv", m.as_str()),
            report::steps_csv(mc.first_run.method(m)),
        )?;
        put(
            format!("monte_carlo_{}.csv", m.as_str()),
            report::monte_carlo_csv(mc.method(m), mc.runs, mc.nees_band),
        )?;
    }
    paths.extend(write_figures(dir, "", mc, true)?);
    Ok(paths)
}

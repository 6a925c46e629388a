//! The UTIAS MR.CLAM file format: one robot's log of a run, read into typed records.
//!
//! A run directory holds (Leung et al., IJRR 30(8), 2011, and the dataset's web page):
//!
//! | file | columns |
//! |---|---|
//! | `Barcodes.dat` | subject, barcode |
//! | `Landmark_Groundtruth.dat` | subject, x (m), y (m), σx (m), σy (m) (Vicon survey) |
//! | `RobotN_Odometry.dat` | time (s), forward speed v (m/s), turn rate ω (rad/s) |
//! | `RobotN_Measurement.dat` | time (s), **barcode**, range (m), bearing (rad) |
//! | `RobotN_Groundtruth.dat` (optional) | time (s), x (m), y (m), heading (rad) (Vicon) |
//!
//! Conventions, checked against the data (docs/real_data_notes.md):
//! - subjects 1–5 are the robots, 6–20 the landmarks; the measurement files name the
//!   barcode read off the target, which `Barcodes.dat` maps to the subject;
//! - ω and the bearing are counter-clockwise positive about the body z axis, the bearing
//!   zero straight ahead (the camera is aligned with the body frame);
//! - each odometry line holds the speed and turn rate that apply from its stamp until
//!   the next line's stamp (about 67 Hz, irregular, with repeated stamps and gaps of
//!   up to ~1.3 s);
//! - the measurements that share one stamp come from one camera frame: one scan.
//!
//! Any file may be gzip-compressed (detected by its magic bytes, whatever its name), so
//! the repository can carry the runs at a tenth of their size.

use std::collections::BTreeMap;
use std::io::Read;
use std::ops::RangeInclusive;
use std::path::{Path, PathBuf};

use super::error::DatasetError;
use super::parse::{check_order, data_lines};
use crate::sensor::Detection;
use crate::world::TrueLandmark;

/// Subject numbers of the robots; every other subject is a landmark.
pub const ROBOT_SUBJECTS: RangeInclusive<u32> = 1..=5;

/// One odometry line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometryRecord {
    /// Stamp, ns of the dataset clock (Unix time).
    pub stamp_ns: i64,
    /// Forward speed, m/s, applying from this stamp to the next line's.
    pub v_mps: f64,
    /// Turn rate, rad/s (counter-clockwise positive), likewise.
    pub omega_radps: f64,
}

/// One measurement line, before the barcode is resolved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasurementRecord {
    /// Stamp, ns.
    pub stamp_ns: i64,
    /// Barcode read off the target.
    pub barcode: u32,
    /// Range, m.
    pub range_m: f64,
    /// Body-frame bearing, rad (counter-clockwise positive, 0 straight ahead).
    pub bearing_rad: f64,
}

/// One line of a robot groundtruth file (Vicon), when the file is present.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundtruthRecord {
    /// Stamp, ns.
    pub stamp_ns: i64,
    /// Pose `[x_m, y_m, theta_rad]` in the Vicon frame.
    pub pose: [f64; 3],
}

/// A surveyed landmark.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LandmarkTruth {
    /// Subject number (6–20 in MR.CLAM).
    pub subject: u32,
    /// Position x, m (Vicon frame).
    pub x_m: f64,
    /// Position y, m.
    pub y_m: f64,
    /// Survey standard deviation in x, m.
    pub x_std_m: f64,
    /// Survey standard deviation in y, m.
    pub y_std_m: f64,
}

/// What a barcode stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Subject {
    /// One of the robots, by subject number.
    Robot(u32),
    /// A landmark, by subject number.
    Landmark(u32),
}

/// The barcode → subject table of a run.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Barcodes {
    subject_of: BTreeMap<u32, u32>,
}

impl Barcodes {
    /// Parses `Barcodes.dat` text; `path` only names the file in errors.
    pub fn parse(path: &Path, text: &str) -> Result<Barcodes, DatasetError> {
        let mut subject_of = BTreeMap::new();
        let mut subjects = BTreeMap::new();
        for f in data_lines(path, text) {
            f.expect_columns(2, "subject barcode")?;
            let subject = f.integer(0, "subject")?;
            let barcode = f.integer(1, "barcode")?;
            if subject_of.insert(barcode, subject).is_some() {
                return Err(f.error(format!("barcode {barcode} is listed twice")));
            }
            if subjects.insert(subject, barcode).is_some() {
                return Err(f.error(format!("subject {subject} is listed twice")));
            }
        }
        Ok(Barcodes { subject_of })
    }

    /// The subject a barcode names, or `None` for a barcode not in the table (a misread).
    pub fn subject(&self, barcode: u32) -> Option<Subject> {
        self.subject_of.get(&barcode).map(|&s| {
            if ROBOT_SUBJECTS.contains(&s) {
                Subject::Robot(s)
            } else {
                Subject::Landmark(s)
            }
        })
    }

    /// The barcode of a subject.
    pub fn barcode_of(&self, subject: u32) -> Option<u32> {
        self.subject_of
            .iter()
            .find_map(|(&b, &s)| (s == subject).then_some(b))
    }
}

/// A detection of another robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotDetection {
    /// The robot seen (subject 1–5).
    pub subject: u32,
    /// Range, m.
    pub range_m: f64,
    /// Body-frame bearing, rad.
    pub bearing_rad: f64,
}

/// A detection whose barcode is not in `Barcodes.dat`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnknownDetection {
    /// The barcode as read.
    pub barcode: u32,
    /// Range, m.
    pub range_m: f64,
    /// Body-frame bearing, rad.
    pub bearing_rad: f64,
}

/// All measurements of one camera frame, split by what they saw.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DatasetScan {
    /// Stamp, ns.
    pub stamp_ns: i64,
    /// Landmark detections, `id` = the landmark's subject number, in file order.
    pub landmarks: Vec<Detection>,
    /// Detections of other robots (never landmark observations).
    pub robots: Vec<RobotDetection>,
    /// Detections of barcodes that no subject carries.
    pub unknown: Vec<UnknownDetection>,
}

/// Paths of the files one robot's log is read from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RobotFiles {
    /// Robot number, 1–5.
    pub robot: u32,
    /// `Barcodes.dat`.
    pub barcodes: PathBuf,
    /// `Landmark_Groundtruth.dat`.
    pub landmark_groundtruth: PathBuf,
    /// `RobotN_Odometry.dat`.
    pub odometry: PathBuf,
    /// `RobotN_Measurement.dat`.
    pub measurement: PathBuf,
    /// `RobotN_Groundtruth.dat`, if the run directory has it.
    pub groundtruth: Option<PathBuf>,
}

impl RobotFiles {
    /// The files of robot `robot` in a run directory, each as `NAME.dat` or `NAME.dat.gz`.
    pub fn in_dir(dir: &Path, robot: u32) -> Result<RobotFiles, DatasetError> {
        if !ROBOT_SUBJECTS.contains(&robot) {
            return Err(DatasetError::Invalid(format!(
                "robot {robot} is not one of the robots {}–{}",
                ROBOT_SUBJECTS.start(),
                ROBOT_SUBJECTS.end()
            )));
        }
        let find = |name: &str| -> Option<PathBuf> {
            [name.to_string(), format!("{name}.gz")]
                .into_iter()
                .map(|n| dir.join(n))
                .find(|p| p.is_file())
        };
        let need = |name: &str| {
            find(name).ok_or_else(|| DatasetError::Io {
                path: dir.join(name),
                source: std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    "no such file (nor with .gz)",
                ),
            })
        };
        Ok(RobotFiles {
            robot,
            barcodes: need("Barcodes.dat")?,
            landmark_groundtruth: need("Landmark_Groundtruth.dat")?,
            odometry: need(&format!("Robot{robot}_Odometry.dat"))?,
            measurement: need(&format!("Robot{robot}_Measurement.dat"))?,
            groundtruth: find(&format!("Robot{robot}_Groundtruth.dat")),
        })
    }
}

/// Reads a whole file as text, gunzipping it first if it starts with the gzip magic.
pub fn read_text(path: &Path) -> Result<String, DatasetError> {
    let io = |source| DatasetError::Io {
        path: path.to_path_buf(),
        source,
    };
    let bytes = std::fs::read(path).map_err(io)?;
    let bytes = if bytes.starts_with(&[0x1f, 0x8b]) {
        let mut out = Vec::with_capacity(bytes.len() * 10);
        flate2::read::MultiGzDecoder::new(&bytes[..])
            .read_to_end(&mut out)
            .map_err(io)?;
        out
    } else {
        bytes
    };
    String::from_utf8(bytes).map_err(|source| DatasetError::NotText {
        path: path.to_path_buf(),
        source,
    })
}

/// Parses `Landmark_Groundtruth.dat` text.
pub fn parse_landmarks(path: &Path, text: &str) -> Result<Vec<LandmarkTruth>, DatasetError> {
    let mut out: Vec<LandmarkTruth> = Vec::new();
    for f in data_lines(path, text) {
        f.expect_columns(5, "subject x y x-std-dev y-std-dev")?;
        let l = LandmarkTruth {
            subject: f.integer(0, "subject")?,
            x_m: f.float(1, "x")?,
            y_m: f.float(2, "y")?,
            x_std_m: f.float(3, "x std-dev")?,
            y_std_m: f.float(4, "y std-dev")?,
        };
        if out.iter().any(|o| o.subject == l.subject) {
            return Err(f.error(format!("landmark {} is listed twice", l.subject)));
        }
        out.push(l);
    }
    Ok(out)
}

/// Parses `RobotN_Odometry.dat` text; stamps must not go backwards.
pub fn parse_odometry(path: &Path, text: &str) -> Result<Vec<OdometryRecord>, DatasetError> {
    let mut out: Vec<OdometryRecord> = Vec::new();
    for f in data_lines(path, text) {
        f.expect_columns(3, "time forward-velocity angular-velocity")?;
        let r = OdometryRecord {
            stamp_ns: f.stamp(0)?,
            v_mps: f.float(1, "forward velocity")?,
            omega_radps: f.float(2, "angular velocity")?,
        };
        check_order(&f, out.last().map(|p| p.stamp_ns), r.stamp_ns)?;
        out.push(r);
    }
    Ok(out)
}

/// Parses `RobotN_Measurement.dat` text; stamps must not go backwards, ranges must be
/// non-negative and bearings within ±π.
pub fn parse_measurements(path: &Path, text: &str) -> Result<Vec<MeasurementRecord>, DatasetError> {
    let mut out: Vec<MeasurementRecord> = Vec::new();
    for f in data_lines(path, text) {
        f.expect_columns(4, "time barcode range bearing")?;
        let r = MeasurementRecord {
            stamp_ns: f.stamp(0)?,
            barcode: f.integer(1, "barcode")?,
            range_m: f.float(2, "range")?,
            bearing_rad: f.float(3, "bearing")?,
        };
        if r.range_m < 0.0 {
            return Err(f.error(format!("range {} m is negative", r.range_m)));
        }
        if r.bearing_rad.abs() > std::f64::consts::PI {
            return Err(f.error(format!("bearing {} rad is outside ±π", r.bearing_rad)));
        }
        check_order(&f, out.last().map(|p| p.stamp_ns), r.stamp_ns)?;
        out.push(r);
    }
    Ok(out)
}

/// Parses `RobotN_Groundtruth.dat` text.
pub fn parse_groundtruth(path: &Path, text: &str) -> Result<Vec<GroundtruthRecord>, DatasetError> {
    let mut out: Vec<GroundtruthRecord> = Vec::new();
    for f in data_lines(path, text) {
        f.expect_columns(4, "time x y orientation")?;
        let r = GroundtruthRecord {
            stamp_ns: f.stamp(0)?,
            pose: [
                f.float(1, "x")?,
                f.float(2, "y")?,
                f.float(3, "orientation")?,
            ],
        };
        check_order(&f, out.last().map(|p| p.stamp_ns), r.stamp_ns)?;
        out.push(r);
    }
    Ok(out)
}

/// Groups time-ordered measurements into scans (one per distinct stamp) and resolves
/// their barcodes.
pub fn group_scans(records: &[MeasurementRecord], barcodes: &Barcodes) -> Vec<DatasetScan> {
    let mut scans: Vec<DatasetScan> = Vec::new();
    for r in records {
        if scans.last().is_none_or(|s| s.stamp_ns != r.stamp_ns) {
            scans.push(DatasetScan {
                stamp_ns: r.stamp_ns,
                ..DatasetScan::default()
            });
        }
        let scan = scans.last_mut().expect("pushed above");
        match barcodes.subject(r.barcode) {
            Some(Subject::Landmark(subject)) => scan.landmarks.push(Detection {
                range_m: r.range_m,
                bearing_rad: r.bearing_rad,
                id: Some(subject),
            }),
            Some(Subject::Robot(subject)) => scan.robots.push(RobotDetection {
                subject,
                range_m: r.range_m,
                bearing_rad: r.bearing_rad,
            }),
            None => scan.unknown.push(UnknownDetection {
                barcode: r.barcode,
                range_m: r.range_m,
                bearing_rad: r.bearing_rad,
            }),
        }
    }
    scans
}

/// One robot's log of a run: what the estimator may use (odometry, scans) and what only
/// the evaluator may use (the landmark survey, the robot groundtruth if present).
#[derive(Debug, Clone, PartialEq)]
pub struct RobotLog {
    /// Robot number, 1–5.
    pub robot: u32,
    /// Odometry lines in file order (non-decreasing stamps; at least one).
    pub odometry: Vec<OdometryRecord>,
    /// Scans in time order, one per distinct measurement stamp.
    pub scans: Vec<DatasetScan>,
    /// The landmark survey (evaluator only).
    pub landmarks: Vec<LandmarkTruth>,
    /// The robot's Vicon groundtruth, when the run directory has the file (evaluator only).
    pub groundtruth: Option<Vec<GroundtruthRecord>>,
    /// The barcode table the scans were resolved with.
    pub barcodes: Barcodes,
}

impl RobotLog {
    /// Reads and checks every file of `files`.
    pub fn load(files: &RobotFiles) -> Result<RobotLog, DatasetError> {
        let barcodes = Barcodes::parse(&files.barcodes, &read_text(&files.barcodes)?)?;
        if barcodes.barcode_of(files.robot).is_none() {
            return Err(DatasetError::Inconsistent {
                path: files.barcodes.clone(),
                message: format!("robot {} has no barcode", files.robot),
            });
        }
        let landmarks = parse_landmarks(
            &files.landmark_groundtruth,
            &read_text(&files.landmark_groundtruth)?,
        )?;
        let odometry = parse_odometry(&files.odometry, &read_text(&files.odometry)?)?;
        if odometry.is_empty() {
            return Err(DatasetError::Inconsistent {
                path: files.odometry.clone(),
                message: "no odometry lines".into(),
            });
        }
        let measurements = parse_measurements(&files.measurement, &read_text(&files.measurement)?)?;
        let groundtruth = match &files.groundtruth {
            Some(p) => Some(parse_groundtruth(p, &read_text(p)?)?),
            None => None,
        };
        Ok(RobotLog {
            robot: files.robot,
            odometry,
            scans: group_scans(&measurements, &barcodes),
            landmarks,
            groundtruth,
            barcodes,
        })
    }

    /// The surveyed landmarks as the evaluator's truth (ID = subject number).
    pub fn true_landmarks(&self) -> Vec<TrueLandmark> {
        self.landmarks
            .iter()
            .map(|l| TrueLandmark {
                id: l.subject,
                x_m: l.x_m,
                y_m: l.y_m,
            })
            .collect()
    }

    /// Exchanges the surveyed positions of landmarks `a` and `b`, to correct a labelling
    /// error in a survey file: in Dataset 1 the positions given for subjects 11 and 17 fit
    /// every robot's detections of the other subject (docs/real_data_notes.md).
    pub fn swap_landmark_positions(&mut self, a: u32, b: u32) -> Result<(), DatasetError> {
        let find = |s: u32| {
            self.landmarks
                .iter()
                .position(|l| l.subject == s)
                .ok_or_else(|| DatasetError::Invalid(format!("landmark {s} is not surveyed")))
        };
        let (i, j) = (find(a)?, find(b)?);
        let (la, lb) = (self.landmarks[i], self.landmarks[j]);
        self.landmarks[i] = LandmarkTruth { subject: a, ..lb };
        self.landmarks[j] = LandmarkTruth { subject: b, ..la };
        Ok(())
    }

    /// Multiplies every landmark detection's range by `scale` (> 0): a range calibration
    /// correction of the camera.
    pub fn scale_ranges(&mut self, scale: f64) -> Result<(), DatasetError> {
        if !(scale.is_finite() && scale > 0.0) {
            return Err(DatasetError::Invalid(format!(
                "range_scale must be finite and > 0, got {scale}"
            )));
        }
        for d in self.scans.iter_mut().flat_map(|s| s.landmarks.iter_mut()) {
            d.range_m *= scale;
        }
        Ok(())
    }
}

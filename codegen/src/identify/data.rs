//! The measurements file: joint positions, optionally velocities, and joint torques sampled
//! at a constant period, read from and written to CSV (the format is described in the
//! [module documentation](super)).

use std::fmt::Write as _;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use crate::error::Error;
use crate::trajectory::format_f64;

/// The most samples (data rows) a measurements file may hold. Beyond it the file is
/// rejected, not truncated: ten million samples is almost three hours at 1 kHz, more than
/// an identification motion needs, and holding more would take gigabytes.
pub const MAX_SAMPLES: usize = 10_000_000;

/// The longest line read, in bytes: a file without line breaks (or not text at all) is
/// rejected at this length instead of being read whole.
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// How far (relative to the first step) a time step may differ from the first one before
/// the sampling is taken as non-uniform: the filters assume one constant period.
pub const SAMPLING_TOLERANCE: f64 = 1e-6;

/// Measured joint data; `q[i]`, `qd[i]` and `tau[i]` are the joint vectors at `t[i]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurements {
    /// Sample times (s), strictly increasing and uniformly spaced.
    pub t: Vec<f64>,
    /// Joint positions (rad or m), per sample.
    pub q: Vec<Vec<f64>>,
    /// Measured joint velocities (rad/s or m/s), per sample, when the file has them.
    pub qd: Option<Vec<Vec<f64>>>,
    /// Joint torques or forces (N m or N), per sample.
    pub tau: Vec<Vec<f64>>,
}

impl Measurements {
    /// Number of joints (0 when there are no samples).
    pub fn dof(&self) -> usize {
        self.q.first().map_or(0, Vec::len)
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The CSV header of these measurements (with the velocity columns when `qd` is set).
    pub fn header(&self) -> String {
        Layout {
            dof: self.dof(),
            velocities: self.qd.is_some(),
        }
        .names()
        .join(",")
    }

    /// The CSV text: the header, then one row per sample, every float in its shortest
    /// round-trip form (written and read back, the measurements are bit-identical).
    pub fn to_csv(&self) -> String {
        let mut out = self.header();
        out.push('\n');
        for (i, &t) in self.t.iter().enumerate() {
            out.push_str(&format_f64(t));
            let qd = self.qd.as_ref().and_then(|qd| qd.get(i));
            let rows = [self.q.get(i), qd, self.tau.get(i)];
            for x in rows.into_iter().flatten().flatten() {
                let _ = write!(out, ",{}", format_f64(*x));
            }
            out.push('\n');
        }
        out
    }

    /// Writes [`to_csv`](Self::to_csv) to `path`, atomically (the old file or the new one,
    /// never half of it).
    pub fn write_csv(&self, path: &Path) -> Result<(), Error> {
        crate::output::write_file(path, self.to_csv().as_bytes())
    }

    /// Reads a measurements file for a robot with `dof` joints: a regular file (a FIFO
    /// would block) of at most [`crate::robot::MAX_DATA_BYTES`], like every other data file,
    /// read line by line: [`MAX_SAMPLES`] rows of at most [`MAX_LINE_BYTES`] each.
    pub fn read_csv(path: &Path, dof: usize) -> Result<Measurements, Error> {
        let meta = crate::robot::regular_file(path, "file")?;
        let limit = crate::robot::MAX_DATA_BYTES;
        if meta.len() > limit {
            return Err(Error::input(
                path,
                "file",
                format!(
                    "the file has {} bytes, beyond the limit of {limit} bytes",
                    meta.len()
                ),
            ));
        }
        let file = std::fs::File::open(path).map_err(|e| Error::read(path, e))?;
        // the length can change between the check and the read: never read more than it
        let mut reader = BufReader::new(file.take(limit + 1));
        let mut parser = Parser::new(path, dof)?;
        let mut line = String::new();
        let mut number = 0;
        loop {
            number += 1;
            line.clear();
            let read = reader
                .by_ref()
                .take(MAX_LINE_BYTES as u64 + 1)
                .read_line(&mut line);
            match read {
                Ok(0) => break,
                Ok(_) => {}
                Err(e) if e.kind() == std::io::ErrorKind::InvalidData => {
                    return Err(Error::input(
                        path,
                        format!("row {number}"),
                        "not UTF-8 text",
                    ))
                }
                Err(e) => return Err(Error::read(path, e)),
            }
            if line.len() > MAX_LINE_BYTES {
                return Err(Error::input(
                    path,
                    format!("row {number}"),
                    format!("the line is longer than {MAX_LINE_BYTES} bytes"),
                ));
            }
            parser.line(number, &line)?;
        }
        parser.finish()
    }

    /// Parses CSV text for a robot with `dof` joints; `file` names the input in errors.
    pub fn parse_csv(text: &str, file: &Path, dof: usize) -> Result<Measurements, Error> {
        parse_capped(text, file, dof, MAX_SAMPLES)
    }
}

/// [`Measurements::parse_csv`] with another sample limit (the tests' small one).
pub(crate) fn parse_capped(
    text: &str,
    file: &Path,
    dof: usize,
    max_samples: usize,
) -> Result<Measurements, Error> {
    let mut parser = Parser::new(file, dof)?;
    parser.max_samples = max_samples;
    for (i, line) in text.lines().enumerate() {
        parser.line(i + 1, line)?;
    }
    parser.finish()
}

/// Which columns a file has.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Layout {
    dof: usize,
    velocities: bool,
}

impl Layout {
    fn names(self) -> Vec<String> {
        let mut names = vec!["t".to_string()];
        let prefixes: &[&str] = if self.velocities {
            &["q", "qd", "tau"]
        } else {
            &["q", "tau"]
        };
        for prefix in prefixes {
            names.extend((1..=self.dof).map(|j| format!("{prefix}{j}")));
        }
        names
    }

    /// The layout whose header is exactly `names`, for any number of joints.
    fn of_header(names: &[&str]) -> Option<Layout> {
        let n = names.len().checked_sub(1)?;
        [false, true]
            .into_iter()
            .filter_map(|velocities| {
                let per = if velocities { 3 } else { 2 };
                (n > 0 && n % per == 0).then_some(Layout {
                    dof: n / per,
                    velocities,
                })
            })
            .find(|l| l.names().iter().zip(names).all(|(a, b)| a == b))
    }

    fn describe(dof: usize) -> String {
        let a = Layout {
            dof,
            velocities: false,
        };
        let b = Layout {
            dof,
            velocities: true,
        };
        format!("`{}` or `{}`", a.names().join(","), b.names().join(","))
    }
}

/// The header's layout for a robot with `dof` joints, or why it is wrong.
fn parse_header(names: &[&str], dof: usize) -> Result<Layout, (Option<usize>, String)> {
    let expected = Layout::describe(dof);
    if let Some(layout) = Layout::of_header(names) {
        if layout.dof == dof {
            return Ok(layout);
        }
        return Err((
            None,
            format!(
                "the data have {} joints, the robot has {dof}: expected the header {expected}",
                layout.dof
            ),
        ));
    }
    let velocities = names.iter().any(|n| n.starts_with("qd"));
    let layout = Layout { dof, velocities };
    let want = layout.names();
    let known = |name: &str| {
        Layout {
            dof,
            velocities: true,
        }
        .names()
        .iter()
        .any(|n| n == name)
    };
    for (c, name) in names.iter().enumerate() {
        if !known(name) {
            return Err((
                Some(c),
                format!("unknown column `{name}`: expected the header {expected}"),
            ));
        }
        match want.get(c) {
            Some(w) if w == name => {}
            Some(w) => {
                return Err((
                    Some(c),
                    format!("column `{name}` where `{w}` belongs: expected the header {expected}"),
                ))
            }
            None => break,
        }
    }
    Err((
        None,
        format!(
            "{} columns, where {} has {}: expected the header {expected}",
            names.len(),
            if velocities {
                "a header with velocities"
            } else {
                "a header without velocities"
            },
            want.len()
        ),
    ))
}

/// The CSV reader's state, fed one line at a time (from a string or a file).
struct Parser<'a> {
    file: &'a Path,
    dof: usize,
    layout: Option<(Layout, Vec<String>)>,
    header_line: usize,
    values: Vec<f64>,
    data: Measurements,
    max_samples: usize,
}

impl<'a> Parser<'a> {
    fn new(file: &'a Path, dof: usize) -> Result<Parser<'a>, Error> {
        if dof == 0 {
            return Err(Error::input(file, "header", "the robot has no joints"));
        }
        Ok(Parser {
            file,
            dof,
            layout: None,
            header_line: 0,
            values: Vec::new(),
            data: Measurements {
                t: Vec::new(),
                q: Vec::new(),
                qd: None,
                tau: Vec::new(),
            },
            max_samples: MAX_SAMPLES,
        })
    }

    fn line(&mut self, number: usize, line: &str) -> Result<(), Error> {
        let text = line.trim();
        if text.is_empty() || text.starts_with('#') {
            return Ok(());
        }
        let Some((layout, columns)) = &self.layout else {
            return self.header(number, text);
        };
        let (layout, file) = (*layout, self.file);
        let mut count = 0;
        self.values.clear();
        for field in text.split(',') {
            count += 1;
            if count > columns.len() {
                continue;
            }
            let at = || format!("row {number}, column {}", columns[count - 1]);
            let field = field.trim();
            let x: f64 = field
                .parse()
                .map_err(|_| Error::input(file, at(), format!("`{field}` is not a number")))?;
            if !x.is_finite() {
                return Err(Error::input(file, at(), format!("`{field}` is not finite")));
            }
            self.values.push(x);
        }
        if count != columns.len() {
            return Err(Error::input(
                file,
                format!("row {number}"),
                format!("{count} columns, the header has {}", columns.len()),
            ));
        }
        if self.data.t.len() >= self.max_samples {
            return Err(Error::input(
                file,
                format!("row {number}"),
                format!(
                    "more than {} samples, the most a measurements file may hold",
                    self.max_samples
                ),
            ));
        }
        let t = self.values[0];
        check_time(&self.data.t, t)
            .map_err(|reason| Error::input(file, format!("row {number}, column t"), reason))?;
        let n = self.dof;
        let (q, rest) = self.values[1..].split_at(n);
        self.data.t.push(t);
        self.data.q.push(q.to_vec());
        if layout.velocities {
            let (qd, tau) = rest.split_at(n);
            self.data.qd.get_or_insert_with(Vec::new).push(qd.to_vec());
            self.data.tau.push(tau.to_vec());
        } else {
            self.data.tau.push(rest.to_vec());
        }
        Ok(())
    }

    fn header(&mut self, number: usize, text: &str) -> Result<(), Error> {
        let names: Vec<&str> = text.split(',').map(str::trim).collect();
        if names.first().is_some_and(|n| n.parse::<f64>().is_ok()) {
            return Err(Error::input(
                self.file,
                format!("row {number}"),
                format!(
                    "a row of numbers where the header belongs: expected the header {}",
                    Layout::describe(self.dof)
                ),
            ));
        }
        let layout = parse_header(&names, self.dof).map_err(|(column, reason)| {
            let field = match column {
                Some(c) => format!("row {number}, column {}", c + 1),
                None => format!("row {number}"),
            };
            Error::input(self.file, field, reason)
        })?;
        self.header_line = number;
        self.layout = Some((layout, layout.names()));
        Ok(())
    }

    fn finish(self) -> Result<Measurements, Error> {
        let Some((layout, _)) = self.layout else {
            return Err(Error::input(
                self.file,
                "header",
                format!("no header line: expected {}", Layout::describe(self.dof)),
            ));
        };
        if self.data.is_empty() {
            return Err(Error::input(
                self.file,
                format!("row {}", self.header_line),
                "no samples after the header",
            ));
        }
        debug_assert_eq!(layout.velocities, self.data.qd.is_some());
        Ok(self.data)
    }
}

/// Whether `t` may follow the samples `times`: strictly later, and (from the third sample
/// on) one step of the same period as the first step.
pub(crate) fn check_time(times: &[f64], t: f64) -> Result<(), String> {
    let Some(&prev) = times.last() else {
        return Ok(());
    };
    if t <= prev {
        return Err(format!(
            "time {} is not after the previous sample's {}",
            format_f64(t),
            format_f64(prev)
        ));
    }
    if let [first, second, ..] = times {
        let period = second - first;
        let step = t - prev;
        if (step - period).abs() > SAMPLING_TOLERANCE * period {
            return Err(format!(
                "a time step of {} s where the first step is {} s: the samples must be \
                 uniformly spaced (within a relative {SAMPLING_TOLERANCE:e}), since the \
                 filters assume one constant period",
                format_f64(step),
                format_f64(period)
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file() -> &'static Path {
        Path::new("m.csv")
    }

    fn parse(text: &str, dof: usize) -> Result<Measurements, Error> {
        Measurements::parse_csv(text, file(), dof)
    }

    /// The field and reason of an input error on `m.csv`.
    fn fails(text: &str, dof: usize) -> (String, String) {
        match parse(text, dof) {
            Err(Error::Input {
                file: f,
                field,
                reason,
            }) => {
                assert_eq!(f, file());
                (field, reason)
            }
            other => panic!("not an input error: {other:?}"),
        }
    }

    const GOOD: &str = "# a comment\n\nt,q1,q2,tau1,tau2\n0,0.1,0.2,1,2\n\n0.001,0.11,0.21,1.1,2.1\n# more\n0.002,0.12,0.22,1.2,2.2\n";

    #[test]
    fn reads_positions_and_torques_skipping_comments() {
        let m = parse(GOOD, 2).unwrap();
        assert_eq!(m.t, vec![0.0, 0.001, 0.002]);
        assert_eq!(m.q[1], vec![0.11, 0.21]);
        assert_eq!(m.tau[2], vec![1.2, 2.2]);
        assert!(m.qd.is_none());
        assert_eq!((m.dof(), m.len()), (2, 3));
        let with = parse("t,q1,qd1,tau1\n0,1,2,3\n0.5,4,5,6\n", 1).unwrap();
        assert_eq!(with.qd, Some(vec![vec![2.0], vec![5.0]]));
        assert_eq!(with.tau, vec![vec![3.0], vec![6.0]]);
    }

    #[test]
    fn csv_round_trips_bit_for_bit() {
        let m = Measurements {
            t: vec![0.0, 0.1, 0.2],
            q: vec![
                vec![0.1 + 0.2, -1e-300],
                vec![1.0 / 3.0, 5e20],
                vec![0.0, -0.0],
            ],
            qd: Some(vec![
                vec![1.0, 2.0],
                vec![3.0, f64::MIN_POSITIVE],
                vec![7.0, 8.0],
            ]),
            tau: vec![
                vec![std::f64::consts::PI, 1.0],
                vec![2.0, 3.0],
                vec![4.0, 5.0],
            ],
        };
        let text = m.to_csv();
        assert!(text.starts_with("t,q1,q2,qd1,qd2,tau1,tau2\n"), "{text}");
        let back = parse(&text, 2).unwrap();
        assert_eq!(back.to_csv(), text);
        for (a, b) in back.q.iter().flatten().zip(m.q.iter().flatten()) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
        assert_eq!(back, m);
        // through a file
        let dir = std::env::temp_dir().join(format!("dynsimp-identify-{}", std::process::id()));
        let path = dir.join("m.csv");
        m.write_csv(&path).unwrap();
        assert_eq!(Measurements::read_csv(&path, 2).unwrap(), m);
        let e = Measurements::read_csv(&dir.join("missing.csv"), 2).unwrap_err();
        // the file's name and why it could not be read
        let text = e.to_string();
        assert!(
            text.contains("missing.csv") && text.contains("cannot read"),
            "{text}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_bad_value_names_its_row_and_column() {
        let (field, reason) = fails("t,q1,q2,tau1,tau2\n0,1,2,3,4\n0.1,1,abc,3,4\n", 2);
        assert_eq!(field, "row 3, column q2");
        assert_eq!(reason, "`abc` is not a number");
        let (field, reason) = fails("# c\nt,q1,tau1\n0,1,2\n\n0.1,NaN,2\n", 1);
        assert_eq!(
            (field.as_str(), reason.as_str()),
            ("row 5, column q1", "`NaN` is not finite")
        );
        let (field, reason) = fails("t,q1,tau1\n0,1,inf\n", 1);
        assert_eq!(
            (field.as_str(), reason.as_str()),
            ("row 2, column tau1", "`inf` is not finite")
        );
        let (field, _) = fails("t,q1,qd1,tau1\n0,1,,3\n", 1);
        assert_eq!(field, "row 2, column qd1");
    }

    #[test]
    fn a_row_of_the_wrong_length_is_rejected() {
        let (field, reason) = fails("t,q1,q2,tau1,tau2\n0,1,2,3,4\n0.1,1,2,3\n", 2);
        assert_eq!(
            (field.as_str(), reason.as_str()),
            ("row 3", "4 columns, the header has 5")
        );
        let (field, reason) = fails("t,q1,tau1\n0,1,2,3\n", 1);
        assert_eq!(
            (field.as_str(), reason.as_str()),
            ("row 2", "4 columns, the header has 3")
        );
    }

    #[test]
    fn a_wrong_header_says_what_is_expected() {
        let (field, reason) = fails("t,q1,q2,torque1,tau2\n", 2);
        assert_eq!(field, "row 1, column 4");
        assert!(reason.starts_with("unknown column `torque1`"), "{reason}");
        assert!(
            reason.contains("`t,q1,q2,tau1,tau2` or `t,q1,q2,qd1,qd2,tau1,tau2`"),
            "{reason}"
        );
        let (field, reason) = fails("# x\nt,q1,tau1,q2,tau2\n", 2);
        assert_eq!(field, "row 2, column 3");
        assert!(
            reason.starts_with("column `tau1` where `q2` belongs"),
            "{reason}"
        );
        let (field, reason) = fails("t,q1,q2,q3,tau1,tau2,tau3\n", 2);
        assert_eq!(field, "row 1");
        assert!(
            reason.starts_with("the data have 3 joints, the robot has 2"),
            "{reason}"
        );
        let (field, reason) = fails("t,q1,q2,tau1\n", 2);
        assert_eq!(field, "row 1");
        assert!(
            reason.starts_with("4 columns, where a header without velocities has 5"),
            "{reason}"
        );
        let (field, reason) = fails("0,1,2\n0.1,1,2\n", 1);
        assert_eq!(field, "row 1");
        assert!(
            reason.starts_with("a row of numbers where the header belongs"),
            "{reason}"
        );
        let (field, reason) = fails("# only comments\n\n", 1);
        assert_eq!(field, "header");
        assert!(reason.starts_with("no header line"), "{reason}");
        let (field, reason) = fails("t,q1,tau1\n# no data\n", 1);
        assert_eq!(
            (field.as_str(), reason.as_str()),
            ("row 1", "no samples after the header")
        );
        assert!(parse("t,tau1\n0,1\n", 0).is_err());
    }

    #[test]
    fn time_must_increase_uniformly() {
        let (field, reason) = fails("t,q1,tau1\n0,1,2\n0.1,1,2\n0.1,1,2\n", 1);
        assert_eq!(field, "row 4, column t");
        assert_eq!(reason, "time 0.1 is not after the previous sample's 0.1");
        let (field, reason) = fails("t,q1,tau1\n0,1,2\n0.1,1,2\n0.05,1,2\n", 1);
        assert_eq!(field, "row 4, column t");
        assert!(reason.starts_with("time 0.05 is not after"), "{reason}");
        // a missing sample: a step of 2 h
        let (field, reason) = fails("t,q1,tau1\n0,1,2\n0.1,1,2\n0.2,1,2\n0.4,1,2\n", 1);
        assert_eq!(field, "row 5, column t");
        assert!(reason.contains("must be uniformly spaced"), "{reason}");
        // rounding of the decimal times is well within the tolerance
        let text: String = std::iter::once("t,q1,tau1\n".to_string())
            .chain((0..1000).map(|i| format!("{},0,0\n", format_f64(i as f64 * 1.2e-3))))
            .collect();
        assert_eq!(parse(&text, 1).unwrap().len(), 1000);
    }

    #[test]
    fn too_many_samples_are_refused() {
        let text = "t,q1,tau1\n0,1,2\n1,1,2\n2,1,2\n3,1,2\n";
        assert_eq!(parse_capped(text, file(), 1, 4).unwrap().len(), 4);
        match parse_capped(text, file(), 1, 3) {
            Err(Error::Input { field, reason, .. }) => {
                assert_eq!(field, "row 5");
                assert!(reason.starts_with("more than 3 samples"), "{reason}");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_file_that_is_not_text_is_refused() {
        let dir = std::env::temp_dir().join(format!("dynsimp-identify-bin-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("m.csv");
        std::fs::write(&path, b"t,q1,tau1\n0,1,\xff\n").unwrap();
        let e = Measurements::read_csv(&path, 1).unwrap_err();
        assert!(
            matches!(e, Error::Input { ref field, .. } if field == "row 2"),
            "{e}"
        );
        let long = vec![b'1'; MAX_LINE_BYTES + 10];
        std::fs::write(&path, long).unwrap();
        let e = Measurements::read_csv(&path, 1).unwrap_err();
        assert!(e.to_string().contains("longer than"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

//! The image's report against the host's, value by value, and the image's values parsed.

use std::fmt;

use super::Values;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    F32,
    F64,
}

impl fmt::Display for Precision {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        })
    }
}

impl Precision {
    /// The value of a hex token of the report (`None` if it is not one).
    fn value(self, token: &str) -> Option<f64> {
        let bits = u64::from_str_radix(token, 16).ok()?;
        match self {
            Precision::F32 => Some(f64::from(f32::from_bits(u32::try_from(bits).ok()?))),
            Precision::F64 => Some(f64::from_bits(bits)),
        }
    }
}

/// How the two reports compare.
#[derive(Debug, Default)]
pub struct BitComparison {
    pub lines: usize,
    pub values: usize,
    pub identical: usize,
    pub both_nan: usize,
    /// `robot state function [index]: image vs host`
    pub different: Vec<String>,
    /// lines missing, extra, or not of the same function
    pub structure: Vec<String>,
}

/// The number of the first tokens of a line that name it (`robot state function`).
const NAME_TOKENS: usize = 3;

pub fn compare_reports(image: &str, host: &str, precision: Precision) -> BitComparison {
    let mut c = BitComparison::default();
    let (image_lines, host_lines): (Vec<&str>, Vec<&str>) = (
        image.lines().filter(|l| !l.is_empty()).collect(),
        host.lines().collect(),
    );
    if image_lines.len() != host_lines.len() {
        c.structure.push(format!(
            "{} lines from the image, {} from the host (the image's output is cut short or \
             not this report)",
            image_lines.len(),
            host_lines.len()
        ));
    }
    for (a, b) in image_lines.iter().zip(&host_lines) {
        c.lines += 1;
        let (ta, tb): (Vec<&str>, Vec<&str>) =
            (a.split(' ').collect(), b.split(' ').collect());
        let is_values = ta.len() > NAME_TOKENS && ta[1].parse::<usize>().is_ok();
        if !is_values || ta[2] == "state" || ta[2] == "in_box" {
            if a != b {
                c.structure.push(format!("image `{a}` where the host has `{b}`"));
            }
            continue;
        }
        if ta[..NAME_TOKENS] != tb[..NAME_TOKENS.min(tb.len())] || ta.len() != tb.len() {
            c.structure.push(format!("image `{a}` where the host has `{b}`"));
            continue;
        }
        for (k, (x, y)) in ta[NAME_TOKENS..].iter().zip(&tb[NAME_TOKENS..]).enumerate() {
            if *x == "none" || *y == "none" {
                if x != y {
                    c.different.push(format!("{} [{k}]: {x} vs {y}", ta[..3].join(" ")));
                }
                continue;
            }
            c.values += 1;
            if x == y {
                c.identical += 1;
                continue;
            }
            match (precision.value(x), precision.value(y)) {
                // the quiet NaN an invalid operation makes differs by architecture
                // (x86-64: sign set; Arm: clear), so NaN matches NaN
                (Some(u), Some(v)) if u.is_nan() && v.is_nan() => c.both_nan += 1,
                _ => c.different.push(format!("{} [{k}]: {x} vs {y}", ta[..3].join(" "))),
            }
        }
    }
    c
}

/// The image's values by (robot, state, function).
pub fn parse_values(image: &str, precision: Precision) -> Values {
    let mut values = Values::new();
    for line in image.lines() {
        let t: Vec<&str> = line.split(' ').collect();
        let Some(state) = t.get(1).and_then(|s| s.parse::<usize>().ok()) else {
            continue;
        };
        if t.len() < NAME_TOKENS || t[2] == "state" {
            continue;
        }
        let parsed = if t[2] == "in_box" {
            t.get(3).map(|b| vec![if *b == "1" { 1.0 } else { 0.0 }])
        } else if t.get(3) == Some(&"none") {
            None
        } else {
            t[NAME_TOKENS..]
                .iter()
                .map(|x| precision.value(x))
                .collect::<Option<Vec<f64>>>()
        };
        values.insert((t[0].to_string(), state, t[2].to_string()), parsed);
    }
    values
}

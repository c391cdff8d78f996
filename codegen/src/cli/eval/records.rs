//! How `dynsimp eval` writes the states' values: a JSON list, JSON Lines or CSV, one state a
//! line in each, numbers in the shortest form that reads back to the same `f64`.

use serde_json::ser::{CompactFormatter, Formatter};

use super::fields::Shape;

/// The output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// A JSON list, one state's object a line.
    Json,
    /// JSON Lines: one object a line, nothing around them.
    Jsonl,
    /// A header line, then one line of values a state (a field without a value at a state,
    /// forward dynamics without torques, leaves its cells empty).
    Csv,
}

/// The fields a run prints, with their shapes.
pub struct Layout<'a> {
    pub fields: Vec<(&'a str, &'a Shape)>,
    pub format: Format,
}

fn number(out: &mut Vec<u8>, x: f64) {
    // writing into a Vec cannot fail
    let _ = CompactFormatter.write_f64(out, x);
}

fn text(out: &mut Vec<u8>, s: &str) {
    let _ = serde_json::to_writer(&mut *out, s);
}

fn list<T>(out: &mut Vec<u8>, items: &[T], mut each: impl FnMut(&mut Vec<u8>, &T)) {
    out.push(b'[');
    for (k, x) in items.iter().enumerate() {
        if k > 0 {
            out.push(b',');
        }
        each(out, x);
    }
    out.push(b']');
}

impl Layout<'_> {
    /// What comes before the first state.
    pub fn head(&self) -> Vec<u8> {
        match self.format {
            Format::Json => b"[\n".to_vec(),
            Format::Jsonl => Vec::new(),
            Format::Csv => {
                let mut names = Vec::new();
                for (name, shape) in &self.fields {
                    match shape {
                        Shape::Vector(n) => names.extend((1..=*n).map(|i| format!("{name}_{i}"))),
                        Shape::Matrix(r, c) => names.extend(
                            (1..=*r).flat_map(|i| (1..=*c).map(move |j| format!("{name}_{i}_{j}"))),
                        ),
                        Shape::Table(r, cols) => names.extend(
                            (1..=*r)
                                .flat_map(|i| cols.iter().map(move |c| format!("{name}_{i}_{c}"))),
                        ),
                        Shape::Names(_) => {}
                    }
                }
                let mut line = names.join(",").into_bytes();
                line.push(b'\n');
                line
            }
        }
    }

    /// What comes after the last of `count` states.
    pub fn tail(&self, count: usize) -> &'static [u8] {
        match self.format {
            Format::Json if count == 0 => b"]\n",
            Format::Json => b"\n]\n",
            Format::Jsonl | Format::Csv => b"",
        }
    }

    /// State `index`'s line: `values[f]` is field `f`'s values, `None` where it has none.
    pub fn record(&self, out: &mut Vec<u8>, index: usize, values: &[Option<&[f64]>]) {
        match self.format {
            Format::Json | Format::Jsonl => {
                if self.format == Format::Json && index > 0 {
                    out.extend_from_slice(b",\n");
                }
                self.object(out, values);
                if self.format == Format::Jsonl {
                    out.push(b'\n');
                }
            }
            Format::Csv => {
                let mut first = true;
                for ((_, shape), v) in self.fields.iter().zip(values) {
                    for k in 0..shape.len() {
                        if !first {
                            out.push(b',');
                        }
                        first = false;
                        if let Some(v) = v {
                            number(out, v[k]);
                        }
                    }
                }
                out.push(b'\n');
            }
        }
    }

    fn object(&self, out: &mut Vec<u8>, values: &[Option<&[f64]>]) {
        out.push(b'{');
        let mut first = true;
        for ((name, shape), v) in self.fields.iter().zip(values) {
            let Some(v) = v else { continue };
            if !first {
                out.push(b',');
            }
            first = false;
            text(out, name);
            out.push(b':');
            let numbers = |out: &mut Vec<u8>, row: &[f64]| list(out, row, |o, &x| number(o, x));
            match shape {
                Shape::Vector(_) => numbers(out, v),
                Shape::Matrix(_, c) => rows(out, v, *c, numbers),
                Shape::Table(_, cols) => rows(out, v, cols.len(), numbers),
                Shape::Names(names) => list(out, names, |o, s| text(o, s)),
            }
        }
        out.push(b'}');
    }
}

fn rows(out: &mut Vec<u8>, v: &[f64], cols: usize, numbers: impl Fn(&mut Vec<u8>, &[f64])) {
    let rows: Vec<&[f64]> = v.chunks(cols.max(1)).collect();
    list(out, &rows, |o, r| numbers(o, r));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout(format: Format, shapes: &[Shape]) -> (Vec<u8>, Vec<u8>) {
        let names = ["M", "tau", "W_columns", "W"];
        let layout = Layout {
            fields: names.iter().copied().zip(shapes).collect(),
            format,
        };
        let m = [1.0, 0.5, 0.5, 2.0];
        let tau = [-1e-300, 3.0];
        let w = [1.0, 2.0];
        let mut out = Vec::new();
        layout.record(&mut out, 0, &[Some(&m), Some(&tau), Some(&[]), Some(&w)]);
        layout.record(&mut out, 1, &[Some(&m), None, Some(&[]), Some(&w)]);
        (layout.head(), out)
    }

    fn shapes() -> Vec<Shape> {
        vec![
            Shape::Matrix(2, 2),
            Shape::Vector(2),
            Shape::Names(vec!["XX1R".into()]),
            Shape::Table(2, vec!["XX1R".into()]),
        ]
    }

    /// JSON reads back to the same numbers and nesting; an absent field is left out.
    #[test]
    fn json_lines_read_back() {
        let (head, out) = layout(Format::Jsonl, &shapes());
        assert!(head.is_empty());
        let text = String::from_utf8(out).unwrap();
        let lines: Vec<serde_json::Value> = text
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0]["M"], serde_json::json!([[1.0, 0.5], [0.5, 2.0]]));
        assert_eq!(lines[0]["tau"][0].as_f64(), Some(-1e-300));
        assert_eq!(lines[0]["W_columns"], serde_json::json!(["XX1R"]));
        assert_eq!(lines[0]["W"], serde_json::json!([[1.0], [2.0]]));
        assert!(lines[1].get("tau").is_none());
    }

    #[test]
    fn a_json_list_is_one_value() {
        let l = Layout {
            fields: vec![("M", &Shape::Vector(1))],
            format: Format::Json,
        };
        let mut text = l.head();
        l.record(&mut text, 0, &[Some(&[1.5])]);
        l.record(&mut text, 1, &[Some(&[2.5])]);
        text.extend_from_slice(l.tail(2));
        let v: serde_json::Value = serde_json::from_slice(&text).unwrap();
        assert_eq!(v, serde_json::json!([{"M": [1.5]}, {"M": [2.5]}]));
        let mut empty = l.head();
        empty.extend_from_slice(l.tail(0));
        assert_eq!(
            serde_json::from_slice::<serde_json::Value>(&empty).unwrap(),
            serde_json::json!([])
        );
    }

    /// CSV: one header name per value, empty cells where a field has no value.
    #[test]
    fn csv_has_a_name_per_cell() {
        let (head, out) = layout(Format::Csv, &shapes());
        let head = String::from_utf8(head).unwrap();
        assert_eq!(
            head,
            "M_1_1,M_1_2,M_2_1,M_2_2,tau_1,tau_2,W_1_XX1R,W_2_XX1R\n"
        );
        let text = String::from_utf8(out).unwrap();
        let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
        assert_eq!(rows[0].len(), 8);
        assert_eq!(rows[0][5].parse::<f64>().unwrap(), 3.0);
        assert_eq!(rows[1][4], "");
        assert_eq!(rows[1][6].parse::<f64>().unwrap(), 1.0);
    }
}

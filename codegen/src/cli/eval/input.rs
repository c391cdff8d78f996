//! The states file of `dynsimp eval`, read a window at a time: a JSON list of state objects
//! or JSON Lines (one object a line), told apart by the first character. The objects are
//! cut out of the text here and parsed later, on the worker threads, so that the one thread
//! that reads does no more than find where each object ends.

use std::io::BufRead;
use std::path::{Path, PathBuf};

use crate::Error;

/// The longest text one state may take (a state of a thousand joints is about 70 kB).
pub const MAX_STATE_BYTES: usize = 1 << 20;

/// One state as the file writes it.
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Written {
    q: Vec<f64>,
    #[serde(default)]
    qd: Option<Vec<f64>>,
    #[serde(default)]
    qdd: Option<Vec<f64>>,
    #[serde(default)]
    tau: Option<Vec<f64>>,
}

/// One checked state: every vector has one value per joint.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    /// Joint torques, for forward dynamics.
    pub tau: Option<Vec<f64>>,
}

/// Where one state's text sits: in the window's buffer, and in the file.
#[derive(Debug, Clone, Copy)]
pub struct Span {
    pub start: usize,
    pub end: usize,
    pub line: u64,
    pub column: u64,
}

/// Where the reader is between objects.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Between {
    /// Before the first character.
    Start,
    /// After the list's `[`.
    ListOpened,
    /// After an element of the list.
    ListItem,
    /// After a `,` of the list.
    ListComma,
    /// JSON Lines, between objects.
    Lines,
    /// After the list's `]`.
    Closed,
}

/// The object being cut out.
#[derive(Debug, Clone, Copy, Default)]
struct Object {
    depth: u32,
    in_string: bool,
    escaped: bool,
}

/// Cuts a states file into the text of its objects.
pub struct Reader<R> {
    input: R,
    path: PathBuf,
    between: Between,
    object: Option<Object>,
    /// Position of the next byte, 1-based.
    line: u64,
    column: u64,
    /// Index of the next state.
    index: usize,
    started: bool,
}

impl<R: BufRead> Reader<R> {
    pub fn new(input: R, path: &Path) -> Reader<R> {
        Reader {
            input,
            path: path.to_path_buf(),
            between: Between::Start,
            object: None,
            line: 1,
            column: 1,
            index: 0,
            started: false,
        }
    }

    fn error(&self, field: String, reason: impl std::fmt::Display) -> Error {
        Error::input(&self.path, field, reason.to_string())
    }

    fn read_error(&self, e: &std::io::Error) -> Error {
        self.error("file".into(), format!("cannot read the file: {e}"))
    }

    /// The text of up to `max` further states into `buf`, their places into `spans` (both
    /// cleared first); fewer than `max` at the end of the file.
    pub fn window(
        &mut self,
        max: usize,
        buf: &mut Vec<u8>,
        spans: &mut Vec<Span>,
    ) -> Result<(), Error> {
        buf.clear();
        spans.clear();
        if !self.started {
            self.skip_bom()?;
            self.started = true;
        }
        let mut start = (0, 0, 0);
        loop {
            let chunk = match self.input.fill_buf() {
                Ok(c) => c,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(self.read_error(&e)),
            };
            if chunk.is_empty() {
                return self.at_end();
            }
            let chunk = chunk.to_vec();
            let mut i = 0;
            while i < chunk.len() {
                if let Some(mut o) = self.object {
                    let rest = &chunk[i..];
                    let taken = if o.escaped {
                        o.escaped = false;
                        1
                    } else {
                        // jump to the next byte that can change the depth or the string
                        let next = if o.in_string {
                            memchr::memchr2(b'"', b'\\', rest)
                        } else {
                            memchr::memchr3(b'{', b'}', b'"', rest)
                        };
                        match next {
                            None => rest.len(),
                            Some(k) => {
                                match (o.in_string, rest[k]) {
                                    (true, b'\\') => o.escaped = true,
                                    (true, _) => o.in_string = false,
                                    (false, b'"') => o.in_string = true,
                                    (false, b'{') => o.depth += 1,
                                    _ => o.depth -= 1,
                                }
                                k + 1
                            }
                        }
                    };
                    buf.extend_from_slice(&rest[..taken]);
                    self.advance(&rest[..taken]);
                    i += taken;
                    if buf.len() - start.0 > MAX_STATE_BYTES {
                        return Err(self.error(
                            format!("states[{}]", self.index),
                            format!(
                                "line {}: the state is longer than {MAX_STATE_BYTES} bytes",
                                start.1
                            ),
                        ));
                    }
                    if o.depth > 0 {
                        self.object = Some(o);
                        continue;
                    }
                    self.object = None;
                    spans.push(Span {
                        start: start.0,
                        end: buf.len(),
                        line: start.1,
                        column: start.2,
                    });
                    self.index += 1;
                    if self.between != Between::Lines {
                        self.between = Between::ListItem;
                    }
                    if spans.len() == max {
                        self.input.consume(i);
                        return Ok(());
                    }
                    continue;
                }
                let b = chunk[i];
                let (line, column) = (self.line, self.column);
                self.advance(&chunk[i..=i]);
                i += 1;
                if b.is_ascii_whitespace() {
                    continue;
                }
                let next = match (self.between, b) {
                    (Between::Start, b'[') => Some(Between::ListOpened),
                    (Between::ListOpened | Between::ListItem, b']') => Some(Between::Closed),
                    (Between::ListItem, b',') => Some(Between::ListComma),
                    (Between::Start, b'{') => {
                        self.between = Between::Lines;
                        None
                    }
                    (Between::ListOpened | Between::ListComma | Between::Lines, b'{') => None,
                    _ => return Err(self.unexpected(b, line, column)),
                };
                match next {
                    Some(n) => self.between = n,
                    None => {
                        start = (buf.len(), line, column);
                        buf.push(b);
                        self.object = Some(Object {
                            depth: 1,
                            ..Object::default()
                        });
                    }
                }
            }
            self.input.consume(chunk.len());
        }
    }

    /// Moves the position over `text`.
    fn advance(&mut self, text: &[u8]) {
        match memchr::memrchr(b'\n', text) {
            Some(last) => {
                self.line += memchr::memchr_iter(b'\n', text).count() as u64;
                self.column = (text.len() - last) as u64;
            }
            None => self.column += text.len() as u64,
        }
    }

    fn skip_bom(&mut self) -> Result<(), Error> {
        let head = loop {
            match self.input.fill_buf() {
                Ok(c) => break c,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(self.read_error(&e)),
            }
        };
        if head.starts_with(b"\xEF\xBB\xBF") {
            self.input.consume(3);
        }
        Ok(())
    }

    fn unexpected(&self, b: u8, line: u64, column: u64) -> Error {
        let found = if b.is_ascii_graphic() {
            format!("`{}`", b as char)
        } else {
            format!("byte 0x{b:02X}")
        };
        let expected = match self.between {
            Between::Start => "a JSON list `[{…}, …]` or JSON Lines (one `{…}` a line)",
            Between::ListOpened => "a state `{…}` or the list's end `]`",
            Between::ListItem => "`,` or the list's end `]`",
            Between::ListComma => "a state `{…}` after `,`",
            Between::Lines => "a state `{…}` (JSON Lines: one object a line)",
            Between::Closed => "nothing after the list's `]`",
        };
        self.error(
            format!("states[{}]", self.index),
            format!("line {line}, column {column}: expected {expected}, found {found}"),
        )
    }

    fn at_end(&self) -> Result<(), Error> {
        let open = match self.between {
            _ if self.object.is_some() => "the file ends inside this state",
            Between::ListOpened | Between::ListItem | Between::ListComma => {
                "the file ends before the list's `]`"
            }
            _ => return Ok(()),
        };
        Err(self.error(format!("states[{}]", self.index), open))
    }
}

/// The state `index` of `path` from its text: parsed and checked against `dof` joints.
pub fn parse(
    path: &Path,
    index: usize,
    span: &Span,
    text: &[u8],
    dof: usize,
) -> Result<State, Error> {
    let field = format!("states[{index}]");
    let written: Written = serde_json::from_slice(text).map_err(|e| {
        let line = span.line + e.line() as u64 - 1;
        let column = if e.line() <= 1 {
            span.column + e.column() as u64 - 1
        } else {
            e.column() as u64
        };
        let message = e.to_string();
        let reason = message
            .rfind(" at line ")
            .map_or(message.as_str(), |at| &message[..at]);
        Error::input(
            path,
            &field,
            format!("line {line}, column {column}: {reason}"),
        )
    })?;
    let check = |name: &str, v: Option<Vec<f64>>| -> Result<Vec<f64>, Error> {
        let v = v.unwrap_or_else(|| vec![0.0; dof]);
        if v.len() != dof {
            return Err(Error::input(
                path,
                format!("{field}.{name}"),
                format!(
                    "has {} values; the robot has {dof} joints, one value each",
                    v.len()
                ),
            ));
        }
        Ok(v)
    };
    Ok(State {
        q: check("q", Some(written.q))?,
        qd: check("qd", written.qd)?,
        qdd: check("qdd", written.qdd)?,
        tau: match written.tau {
            None => None,
            Some(t) => Some(check("tau", Some(t))?),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The objects' texts of `text`, read in windows of `max`.
    fn cut(text: &str, max: usize) -> Result<Vec<String>, Error> {
        let mut r = Reader::new(
            std::io::BufReader::with_capacity(7, text.as_bytes()),
            Path::new("s"),
        );
        let (mut buf, mut spans, mut all) = (Vec::new(), Vec::new(), Vec::new());
        loop {
            r.window(max, &mut buf, &mut spans)?;
            all.extend(
                spans
                    .iter()
                    .map(|s| String::from_utf8(buf[s.start..s.end].to_vec()).unwrap()),
            );
            if spans.len() < max {
                return Ok(all);
            }
        }
    }

    #[test]
    fn a_list_and_json_lines_give_the_same_objects() {
        let objects = [
            r#"{"q":[1,2]}"#,
            r#"{"q":[3, 4], "qd": [0.5, -1e3]}"#,
            r#"{"q":[5,6],"x":"}{[\"]"}"#,
        ];
        let list = format!(
            "\u{feff}[\n {},\n{} ,{}\n]\n",
            objects[0], objects[1], objects[2]
        );
        let lines = format!("{}\n{}\r\n{}", objects[0], objects[1], objects[2]);
        for text in [&list, &lines] {
            for max in [1, 2, 3, 100] {
                assert_eq!(cut(text, max).unwrap(), objects, "{text:?} by {max}");
            }
        }
        assert!(cut("[]", 4).unwrap().is_empty());
        assert!(cut("", 4).unwrap().is_empty());
    }

    #[test]
    fn broken_lists_name_the_state_line_and_column() {
        let err = |text: &str| cut(text, 10).unwrap_err().to_string();
        let e = err("[{\"q\":[1]},\n {\"q\":[2]} {\"q\":[3]}]");
        assert!(
            e.contains("states[2]") && e.contains("line 2, column 12"),
            "{e}"
        );
        let e = err("[{\"q\":[1]},]");
        assert!(e.contains("states[1]") && e.contains("after `,`"), "{e}");
        let e = err("[{\"q\":[1]}");
        assert!(e.contains("before the list's `]`"), "{e}");
        let e = err("{\"q\":[1]}\n{\"q\":[2");
        assert!(e.contains("states[1]") && e.contains("ends inside"), "{e}");
        let e = err("[{\"q\":[1]}] x");
        assert!(e.contains("nothing after"), "{e}");
        let e = err("q,qd\n1,2");
        assert!(e.contains("states[0]") && e.contains("found `q`"), "{e}");
    }

    #[test]
    fn a_parse_error_is_placed_in_the_file() {
        let span = Span {
            start: 0,
            end: 0,
            line: 7,
            column: 3,
        };
        let e = parse(Path::new("s"), 4, &span, br#"{"q": [1, x]}"#, 2).unwrap_err();
        let e = e.to_string();
        assert!(
            e.contains("states[4]") && e.contains("line 7, column 13"),
            "{e}"
        );
        let e = parse(Path::new("s"), 4, &span, br#"{"q": [1, 2], "qd": [1]}"#, 2).unwrap_err();
        assert!(e.to_string().contains("states[4].qd") && e.to_string().contains("has 1 values"));
        let s = parse(
            Path::new("s"),
            0,
            &span,
            br#"{"q": [1, 2], "tau": [3, 4]}"#,
            2,
        )
        .unwrap();
        assert_eq!(s.qd, vec![0.0, 0.0]);
        assert_eq!(s.tau, Some(vec![3.0, 4.0]));
    }
}

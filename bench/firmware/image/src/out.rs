//! Lines of text for the host, numbers as the hex of their bits (no float formatting on the
//! target: what the host reads is exactly what the target computed).

use crate::rt;

/// Room for the longest line: the Panda's `M` and `H` in `f64`, 56 numbers of 19 characters.
const LINE: usize = 1200;

/// One line being written; sent at `end`.
pub struct Line {
    buf: [u8; LINE],
    len: usize,
}

impl Line {
    pub fn new(tag: &str) -> Line {
        let mut line = Line {
            buf: [0; LINE],
            len: 0,
        };
        line.text(tag);
        line
    }

    fn byte(&mut self, b: u8) {
        // keep room for the newline and the NUL
        if self.len + 2 < self.buf.len() {
            self.buf[self.len] = b;
            self.len += 1;
        }
    }

    pub fn text(&mut self, s: &str) -> &mut Line {
        for &b in s.as_bytes() {
            self.byte(b);
        }
        self
    }

    pub fn word(&mut self, s: &str) -> &mut Line {
        self.text(" ").text(s)
    }

    pub fn hex(&mut self, prefix: &str, bits: u64, digits: u32) -> &mut Line {
        self.word(prefix);
        for i in (0..digits).rev() {
            let d = ((bits >> (4 * i)) & 0xf) as u8;
            self.byte(if d < 10 { b'0' + d } else { b'a' + d - 10 });
        }
        self
    }

    pub fn number(&mut self, n: u32) -> &mut Line {
        self.word("");
        let mut digits = [0u8; 10];
        let mut k = 0;
        let mut n = n;
        loop {
            digits[k] = b'0' + (n % 10) as u8;
            k += 1;
            n /= 10;
            if n == 0 {
                break;
            }
        }
        for i in (0..k).rev() {
            self.byte(digits[i]);
        }
        self
    }

    pub fn end(&mut self) {
        self.buf[self.len] = b'\n';
        self.buf[self.len + 1] = 0;
        rt::write0(&self.buf[..self.len + 2]);
    }
}

/// A value the host can read back: its numbers, each as `f:` (f32) or `d:` (f64) and its bits.
pub trait Words {
    fn words(&self, line: &mut Line);
}

impl Words for f32 {
    fn words(&self, line: &mut Line) {
        line.hex("f:", self.to_bits() as u64, 8);
    }
}

impl Words for f64 {
    fn words(&self, line: &mut Line) {
        line.hex("d:", self.to_bits(), 16);
    }
}

impl<T: Words, const N: usize> Words for [T; N] {
    fn words(&self, line: &mut Line) {
        for x in self {
            x.words(line);
        }
    }
}

impl<A: Words, B: Words> Words for (A, B) {
    fn words(&self, line: &mut Line) {
        self.0.words(line);
        self.1.words(line);
    }
}

impl<T: Words> Words for Option<T> {
    fn words(&self, line: &mut Line) {
        match self {
            Some(x) => x.words(line),
            None => {
                line.word("none");
            }
        }
    }
}

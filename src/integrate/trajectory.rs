//! A trajectory: times, states, and any number of further named columns; CSV out and back.

use super::observe::Stop;
use crate::Error;
use std::io::{BufRead, Write};

/// Times and states of a run, the state's names, and extra named columns (energy, inputs, ...).
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    names: Vec<String>,
    t: Vec<f64>,
    x: Vec<f64>,
    extra: Vec<(String, Vec<f64>)>,
    events: Vec<(usize, f64)>,
    stop: Option<Stop>,
    stats: (usize, usize, usize),
}

impl Trajectory {
    /// Event crossings located during the run, as `(event index, time)`.
    pub fn events(&self) -> &[(usize, f64)] {
        &self.events
    }
    /// How the run ended (`None` for a trajectory read from CSV, or a failed run's).
    pub fn stop(&self) -> Option<&Stop> {
        self.stop.as_ref()
    }
    pub(crate) fn record_event(&mut self, index: usize, t: f64) {
        self.events.push((index, t));
    }
    pub(crate) fn retain_events_before(&mut self, t: f64) {
        self.events.retain(|(_, te)| *te <= t);
    }
    /// An adaptive run's accepted steps, rejected steps and right-hand-side evaluations.
    pub fn step_stats(&self) -> (usize, usize, usize) {
        self.stats
    }
    pub(crate) fn set_stats(&mut self, accepted: usize, rejected: usize, evaluations: usize) {
        self.stats = (accepted, rejected, evaluations);
    }
    pub(crate) fn set_stop(&mut self, s: Stop) {
        self.stop = Some(s);
    }
    /// An empty trajectory with states named `names`.
    pub fn new(names: Vec<String>) -> Trajectory {
        Trajectory {
            names,
            t: Vec::new(),
            x: Vec::new(),
            extra: Vec::new(),
            events: Vec::new(),
            stop: None,
            stats: (0, 0, 0),
        }
    }
    /// Room for `n` samples.
    pub fn reserve(&mut self, n: usize) {
        self.t.reserve(n);
        self.x.reserve(n * self.names.len());
    }
    /// Appends a sample.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] for a state of another length than the names (it would shift every
    /// later row).
    pub fn push(&mut self, t: f64, x: &[f64]) -> Result<(), Error> {
        if x.len() != self.names.len() {
            return Err(Error::LengthMismatch { what: "trajectory row", expected: self.names.len(), got: x.len() });
        }
        if !self.extra.is_empty() {
            return Err(Error::InvalidOption {
                what: "a row pushed after extra columns were added (they would lose a value)".into(),
            });
        }
        self.record(t, x);
        Ok(())
    }
    /// Appends a sample whose length the caller guarantees (the integrators, from the system's `dim`).
    pub(crate) fn record(&mut self, t: f64, x: &[f64]) {
        assert_eq!(x.len(), self.names.len(), "an integrator's state has the system's dimension");
        self.t.push(t);
        self.x.extend_from_slice(x);
    }
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// The state's names.
    pub fn state_names(&self) -> &[String] {
        &self.names
    }
    /// The times.
    pub fn times(&self) -> &[f64] {
        &self.t
    }
    /// Sample `i`'s state; `None` past the last sample (like `slice::get`).
    pub fn state(&self, i: usize) -> Option<&[f64]> {
        (i < self.len()).then(|| self.row(i))
    }
    /// Every sample as `(t, state)`, in order.
    pub fn samples(&self) -> impl ExactSizeIterator<Item = (f64, &[f64])> + '_ {
        (0..self.len()).map(|i| (self.t[i], self.row(i)))
    }
    fn row(&self, i: usize) -> &[f64] {
        let n = self.names.len();
        &self.x[i * n..(i + 1) * n]
    }
    /// The last state, if any.
    pub fn last(&self) -> Option<(f64, &[f64])> {
        (!self.is_empty()).then(|| (self.t[self.len() - 1], self.row(self.len() - 1)))
    }
    /// Adds a named column with one value per sample.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] when `values` has not one value per sample; [`Error::DefinedTwice`] for a
    /// name already used.
    pub fn add_column(&mut self, name: &str, values: Vec<f64>) -> Result<(), Error> {
        if values.len() != self.len() {
            return Err(Error::LengthMismatch { what: "trajectory column", expected: self.len(), got: values.len() });
        }
        if name == "t" || self.column_names().iter().any(|n| n == name) {
            return Err(Error::DefinedTwice { what: "trajectory column", name: name.to_string() });
        }
        self.extra.push((name.to_string(), values));
        Ok(())
    }
    /// Every column's name: `t`, the states, the extra columns.
    pub fn column_names(&self) -> Vec<String> {
        let mut v = vec!["t".to_string()];
        v.extend(self.names.iter().cloned());
        v.extend(self.extra.iter().map(|(n, _)| n.clone()));
        v
    }
    /// One column by name (`t`, a state's name, or an extra column).
    ///
    /// # Errors
    /// [`Error::UnknownName`] when no column has that name.
    pub fn column(&self, name: &str) -> Result<Vec<f64>, Error> {
        if name == "t" {
            return Ok(self.t.clone());
        }
        if let Some(k) = self.names.iter().position(|n| n == name) {
            return Ok((0..self.len()).map(|i| self.row(i)[k]).collect());
        }
        self.extra.iter().find(|(n, _)| n == name).map(|(_, v)| v.clone()).ok_or_else(|| Error::UnknownName {
            what: "column",
            name: name.to_string(),
            known: self.column_names().join(", "),
        })
    }

    /// Writes CSV: a header row naming every column, then one row per sample. Numbers are written in the
    /// shortest form that reads back to the same `f64`; names with commas or quotes are quoted.
    ///
    /// # Errors
    /// [`Error::Io`] when writing fails.
    pub fn write_csv(&self, w: &mut impl Write) -> Result<(), Error> {
        let io = |e: std::io::Error| Error::Io { reason: e.to_string() };
        let header: Vec<String> = self.column_names().iter().map(|n| quote(n)).collect();
        writeln!(w, "{}", header.join(",")).map_err(io)?;
        let mut line = String::new();
        for i in 0..self.len() {
            line.clear();
            line.push_str(&self.t[i].to_string());
            for v in self.row(i).iter().chain(self.extra.iter().map(|(_, c)| &c[i])) {
                line.push(',');
                line.push_str(&v.to_string());
            }
            writeln!(w, "{line}").map_err(io)?;
        }
        Ok(())
    }

    /// Reads CSV written by [`Trajectory::write_csv`]: the first column is `t`, the next `n_states` are the
    /// state, the rest extra columns.
    ///
    /// # Errors
    /// [`Error::Io`]; [`Error::Parse`] naming the line of a malformed row or number.
    pub fn read_csv(r: impl BufRead, n_states: usize) -> Result<Trajectory, Error> {
        let mut lines = r.lines().enumerate();
        // One record: a line, joined with the next ones while a quoted field is open (a name holding
        // a newline is written quoted, across lines); with the number of its first line.
        let mut next_record = || -> Option<Result<(usize, String), Error>> {
            let (k, first) = lines.next()?;
            let mut rec = match first {
                Ok(l) => l,
                Err(e) => return Some(Err(Error::Io { reason: e.to_string() })),
            };
            while rec.matches('"').count() % 2 == 1 {
                match lines.next() {
                    Some((_, Ok(l))) => {
                        rec.push('\n');
                        rec.push_str(&l);
                    }
                    Some((_, Err(e))) => return Some(Err(Error::Io { reason: e.to_string() })),
                    None => break,
                }
            }
            Some(Ok((k + 1, rec)))
        };
        let header = match next_record() {
            Some(rec) => split(&rec?.1, 1)?,
            None => return Err(Error::Parse { line: 1, reason: "no header row".into() }),
        };
        if header.first().map(String::as_str) != Some("t") || n_states >= header.len() {
            return Err(Error::Parse { line: 1, reason: format!("expected `t` and {n_states} state columns") });
        }
        let mut tr = Trajectory::new(header[1..1 + n_states].to_vec());
        let mut extra: Vec<(String, Vec<f64>)> =
            header[1 + n_states..].iter().map(|n| (n.clone(), Vec::new())).collect();
        while let Some(rec) = next_record() {
            let (lineno, line) = rec?;
            if line.is_empty() {
                continue;
            }
            let fields = split(&line, lineno)?;
            if fields.len() != header.len() {
                return Err(Error::Parse {
                    line: lineno,
                    reason: format!("{} fields for {} columns", fields.len(), header.len()),
                });
            }
            let nums: Result<Vec<f64>, Error> = fields
                .iter()
                .map(|f| {
                    f.parse::<f64>()
                        .map_err(|_| Error::Parse { line: lineno, reason: format!("`{f}` is not a number") })
                })
                .collect();
            let nums = nums?;
            tr.record(nums[0], &nums[1..1 + n_states]);
            for (c, v) in extra.iter_mut().zip(&nums[1 + n_states..]) {
                c.1.push(*v);
            }
        }
        tr.extra = extra;
        Ok(tr)
    }
}

fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

fn split(line: &str, lineno: usize) -> Result<Vec<String>, Error> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut chars = line.chars().peekable();
    let mut quoted = false;
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', false) if cur.is_empty() => quoted = true,
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', true) => quoted = false,
            (',', false) => out.push(std::mem::take(&mut cur)),
            (c, _) => cur.push(c),
        }
    }
    if quoted {
        return Err(Error::Parse { line: lineno, reason: "unterminated quote".into() });
    }
    out.push(cur);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trips_exactly_with_awkward_names() {
        let mut tr = Trajectory::new(vec!["x".into(), "theta'".into(), "a,b".into(), "say \"hi\"".into()]);
        tr.push(0.0, &[1.0, -2.5e-300, std::f64::consts::PI, 1.0 / 3.0]).unwrap();
        tr.push(1e-3, &[f64::MAX, f64::MIN_POSITIVE, -0.0, 123456789.12345679]).unwrap();
        tr.add_column("energy", vec![0.1, 0.2]).unwrap();
        let mut buf = Vec::new();
        tr.write_csv(&mut buf).unwrap();
        let text = String::from_utf8(buf.clone()).unwrap();
        assert!(text.starts_with("t,x,theta',\"a,b\",\"say \"\"hi\"\"\",energy\n"), "{text}");
        let back = Trajectory::read_csv(&buf[..], 4).unwrap();
        assert_eq!(back, tr);
    }

    #[test]
    fn columns_and_their_errors() {
        let mut tr = Trajectory::new(vec!["x".into()]);
        tr.push(0.0, &[1.0]).unwrap();
        tr.push(0.5, &[2.0]).unwrap();
        assert_eq!(tr.column("x").unwrap(), vec![1.0, 2.0]);
        assert_eq!(tr.column("t").unwrap(), vec![0.0, 0.5]);
        assert!(matches!(tr.column("y"), Err(Error::UnknownName { what: "column", .. })));
        assert!(matches!(tr.add_column("e", vec![1.0]), Err(Error::LengthMismatch { .. })));
        assert!(matches!(tr.add_column("x", vec![1.0, 2.0]), Err(Error::DefinedTwice { .. })));
        assert!(matches!(Trajectory::read_csv(&b"t,x\n0,zz\n"[..], 1), Err(Error::Parse { line: 2, .. })));
        assert!(matches!(Trajectory::read_csv(&b"t,x\n0,1,2\n"[..], 1), Err(Error::Parse { line: 2, .. })));
        assert!(matches!(Trajectory::read_csv(&b""[..], 1), Err(Error::Parse { line: 1, .. })));
    }
}

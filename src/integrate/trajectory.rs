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
    /// Units of columns, by name (labels only).
    units: Vec<(String, String)>,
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
            units: Vec::new(),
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
    /// Sets the unit of the column `name` (`"m"`, `"rad/s"`): plots label their axes with it. Time is
    /// in seconds whenever any column has a unit.
    ///
    /// ```
    /// let mut tr = symdyn::integrate::Trajectory::new(vec!["x".into()]);
    /// tr.set_unit("x", "m")?;
    /// assert_eq!(tr.unit("x"), Some("m"));
    /// assert_eq!(tr.label("x"), "x [m]");
    /// assert_eq!(tr.label("t"), "t [s]");
    /// assert!(tr.set_unit("y", "m").is_err());
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::UnknownName`] for a column the trajectory does not have, [`Error::InvalidOption`] for
    /// an empty unit or one with a line break.
    pub fn set_unit(&mut self, name: &str, unit: &str) -> Result<(), Error> {
        let names = self.column_names();
        if !names.iter().any(|n| n == name) {
            return Err(Error::UnknownName { what: "column", name: name.to_string(), known: names.join(", ") });
        }
        if unit.trim().is_empty() || unit.contains(['\n', '\r']) {
            return Err(Error::InvalidOption { what: format!("unit {unit:?} of column {name}") });
        }
        self.units.retain(|(n, _)| n != name);
        self.units.push((name.to_string(), unit.to_string()));
        Ok(())
    }
    /// Sets the states' units from a list in state order (`None` leaves one without).
    pub(crate) fn set_state_units(&mut self, units: Vec<Option<String>>) {
        for (name, unit) in self.names.iter().zip(units) {
            if let Some(u) = unit.filter(|u| !u.trim().is_empty() && !u.contains(['\n', '\r'])) {
                self.units.push((name.clone(), u));
            }
        }
    }
    /// The unit of column `name`, if one was set (`t` is in seconds once any column has a unit).
    pub fn unit(&self, name: &str) -> Option<&str> {
        if name == "t" && !self.units.is_empty() && !self.units.iter().any(|(n, _)| n == "t") {
            return Some("s");
        }
        self.units.iter().find(|(n, _)| n == name).map(|(_, u)| u.as_str())
    }
    /// The column's name with its unit, as an axis is labelled: `x [m]`, or `x` without a unit.
    pub fn label(&self, name: &str) -> String {
        match self.unit(name) {
            Some(u) => format!("{name} [{u}]"),
            None => name.to_string(),
        }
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

    /// Writes CSV (the `csv` crate's RFC 4180 quoting: a name with commas, quotes or line breaks
    /// round-trips): a header row naming every column, then one row per sample. Numbers are written
    /// in the shortest form that reads back to the same `f64`.
    ///
    /// # Errors
    /// [`Error::Io`] when writing fails.
    pub fn write_csv(&self, w: &mut impl Write) -> Result<(), Error> {
        let io = |e: csv::Error| Error::Io { reason: e.to_string() };
        let mut out = csv::Writer::from_writer(w);
        out.write_record(self.column_names()).map_err(io)?;
        let mut record: Vec<String> = Vec::with_capacity(1 + self.names.len() + self.extra.len());
        for i in 0..self.len() {
            record.clear();
            record.push(self.t[i].to_string());
            record.extend(self.row(i).iter().chain(self.extra.iter().map(|(_, c)| &c[i])).map(f64::to_string));
            out.write_record(&record).map_err(io)?;
        }
        out.flush().map_err(|e| Error::Io { reason: e.to_string() })
    }

    /// Reads CSV written by [`Trajectory::write_csv`]: the first column is `t`, the next `n_states` are the
    /// state, the rest extra columns.
    ///
    /// # Errors
    /// [`Error::Io`]; [`Error::Parse`] naming the line of a malformed row or number.
    pub fn read_csv(r: impl BufRead, n_states: usize) -> Result<Trajectory, Error> {
        let mut reader = csv::ReaderBuilder::new().has_headers(false).flexible(true).from_reader(r);
        let parse = |e: csv::Error| match e.position() {
            Some(p) => Error::Parse { line: p.line() as usize, reason: e.to_string() },
            None => match e.into_kind() {
                csv::ErrorKind::Io(e) => Error::Io { reason: e.to_string() },
                other => Error::Parse { line: 0, reason: format!("{other:?}") },
            },
        };
        let mut records = reader.records();
        let header: Vec<String> = match records.next() {
            Some(rec) => rec.map_err(parse)?.iter().map(str::to_string).collect(),
            None => return Err(Error::Parse { line: 1, reason: "no header row".into() }),
        };
        if header.first().map(String::as_str) != Some("t") || n_states >= header.len() {
            return Err(Error::Parse { line: 1, reason: format!("expected `t` and {n_states} state columns") });
        }
        let mut tr = Trajectory::new(header[1..1 + n_states].to_vec());
        let mut extra: Vec<(String, Vec<f64>)> =
            header[1 + n_states..].iter().map(|n| (n.clone(), Vec::new())).collect();
        let mut nums: Vec<f64> = Vec::with_capacity(header.len());
        for rec in records {
            let rec = rec.map_err(parse)?;
            let line = rec.position().map_or(0, |p| p.line() as usize);
            if rec.len() == 1 && rec[0].is_empty() {
                continue;
            }
            if rec.len() != header.len() {
                return Err(Error::Parse {
                    line,
                    reason: format!("{} fields for {} columns", rec.len(), header.len()),
                });
            }
            nums.clear();
            for f in rec.iter() {
                nums.push(
                    f.parse::<f64>().map_err(|_| Error::Parse { line, reason: format!("`{f}` is not a number") })?,
                );
            }
            tr.record(nums[0], &nums[1..1 + n_states]);
            for (c, v) in extra.iter_mut().zip(&nums[1 + n_states..]) {
                c.1.push(*v);
            }
        }
        tr.extra = extra;
        Ok(tr)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_round_trips_exactly_with_awkward_names() {
        let mut tr = Trajectory::new(vec![
            "x".into(),
            "theta'".into(),
            "a,b".into(),
            "say \"hi\"".into(),
            "two\nlines".into(),
            "cr\r\nlf".into(),
        ]);
        tr.push(0.0, &[1.0, -2.5e-300, std::f64::consts::PI, 1.0 / 3.0, 5.0, 6.0]).unwrap();
        tr.push(1e-3, &[f64::MAX, f64::MIN_POSITIVE, -0.0, 123456789.12345679, 7.0, 8.0]).unwrap();
        tr.add_column("energy", vec![0.1, 0.2]).unwrap();
        let mut buf = Vec::new();
        tr.write_csv(&mut buf).unwrap();
        let text = String::from_utf8(buf.clone()).unwrap();
        assert!(
            text.starts_with("t,x,theta',\"a,b\",\"say \"\"hi\"\"\",\"two\nlines\",\"cr\r\nlf\",energy\n"),
            "{text}"
        );
        let back = Trajectory::read_csv(&buf[..], 6).unwrap();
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

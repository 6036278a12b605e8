//! Named internal signals of a controller, with a layout fixed at construction.

/// A fixed set of named scalar signals; values are overwritten every tick, never resized.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Signals {
    names: Vec<String>,
    units: Vec<&'static str>,
    values: Vec<f64>,
    /// Per signal: current after every update, even when the caller said it would not read
    /// the signals ([`crate::Controller::set_signals_wanted`]).
    every_tick: Vec<bool>,
}

impl Signals {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a signal (construction time only); returns its index.
    pub fn add(&mut self, name: impl Into<String>, unit: &'static str) -> usize {
        self.names.push(name.into());
        self.units.push(unit);
        self.values.push(0.0);
        self.every_tick.push(false);
        self.values.len() - 1
    }

    /// Adds `count` signals `name[0]`, `name[1]`, …; returns the first index.
    pub fn add_vector(&mut self, name: &str, count: usize, unit: &'static str) -> usize {
        let first = self.values.len();
        for i in 0..count {
            self.add(format!("{name}[{i}]"), unit);
        }
        first
    }

    /// Marks `count` signals from `first` as written on every update (construction time
    /// only): a caller that reads the signals only on some ticks may still read these on every
    /// tick, e.g. for statistics.
    pub fn mark_every_tick(&mut self, first: usize, count: usize) {
        self.every_tick[first..first + count].fill(true);
    }

    /// Whether signal `index` is written on every update ([`Signals::mark_every_tick`]); the
    /// others may be left as they were on ticks whose signals the caller did not want.
    pub fn is_every_tick(&self, index: usize) -> bool {
        self.every_tick[index]
    }

    #[inline]
    pub fn set(&mut self, index: usize, value: f64) {
        self.values[index] = value;
    }

    #[inline]
    pub fn set_slice(&mut self, first: usize, values: &[f64]) {
        self.values[first..first + values.len()].copy_from_slice(values);
    }

    pub fn names(&self) -> &[String] {
        &self.names
    }

    pub fn units(&self) -> &[&'static str] {
        &self.units
    }

    /// All values, to overwrite in place (the layout stays fixed).
    #[inline]
    pub fn values_mut(&mut self) -> &mut [f64] {
        &mut self.values
    }

    #[inline]
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    pub fn len(&self) -> usize {
        self.values.len()
    }

    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Index of a signal by name.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

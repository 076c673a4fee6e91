//! The rows of the CSV files behind the figures, one struct per kind of row, each defined once
//! by [`csv_row!`]: its fields are its columns, in order, so that the header, the CSV text and
//! the columns the Python package hands to NumPy all come from the same definition.
//!
//! Numbers are written as Rust's `Display` writes them (the shortest text that reads back to
//! the same `f64`), an absent value as an empty cell, text quoted only where it must be.

use std::fmt::Write as _;

/// A value in a CSV cell.
pub trait Cell {
    /// Whether the column is one of numbers (an empty cell is then NaN).
    const NUMERIC: bool;

    /// Appends the cell's text to `out`.
    fn write(&self, out: &mut String);

    /// The cell as a number; `None` for text.
    fn number(&self) -> Option<f64>;

    /// The cell as text.
    fn text(&self) -> String {
        let mut s = String::new();
        self.write(&mut s);
        s
    }
}

macro_rules! numeric_cell {
    ($($t:ty),+) => {
        $(impl Cell for $t {
            const NUMERIC: bool = true;

            fn write(&self, out: &mut String) {
                let _ = write!(out, "{self}");
            }

            fn number(&self) -> Option<f64> {
                Some(*self as f64)
            }
        })+
    };
}

numeric_cell!(f64, u64, u32, usize);

/// Text, quoted where it holds a comma, a quote or a line break.
impl Cell for String {
    const NUMERIC: bool = false;

    fn write(&self, out: &mut String) {
        if self.contains([',', '"', '\n']) {
            let _ = write!(out, "\"{}\"", self.replace('"', "\"\""));
        } else {
            out.push_str(self);
        }
    }

    fn number(&self) -> Option<f64> {
        None
    }
}

/// A config word (never quoted: no word holds a comma).
impl Cell for &'static str {
    const NUMERIC: bool = false;

    fn write(&self, out: &mut String) {
        out.push_str(self);
    }

    fn number(&self) -> Option<f64> {
        None
    }
}

/// An empty cell where there is no value.
impl<T: Cell> Cell for Option<T> {
    const NUMERIC: bool = T::NUMERIC;

    fn write(&self, out: &mut String) {
        if let Some(v) = self {
            v.write(out);
        }
    }

    fn number(&self) -> Option<f64> {
        match self {
            Some(v) => v.number(),
            None => T::NUMERIC.then_some(f64::NAN),
        }
    }
}

/// A kind of CSV row.
pub trait Row {
    /// The column names, in order.
    const COLUMNS: &'static [&'static str];

    /// Whether each column is one of numbers.
    const NUMERIC: &'static [bool];

    /// The row's cells, in column order.
    fn cells(&self) -> Vec<&dyn CellDyn>;
}

/// [`Cell`] without its constant, so that a row's cells can be listed together.
pub trait CellDyn {
    /// Appends the cell's text to `out`.
    fn write_to(&self, out: &mut String);
    /// The cell as a number; `None` for text.
    fn number_of(&self) -> Option<f64>;
    /// The cell as text.
    fn text_of(&self) -> String;
}

impl<T: Cell> CellDyn for T {
    fn write_to(&self, out: &mut String) {
        self.write(out)
    }
    fn number_of(&self) -> Option<f64> {
        self.number()
    }
    fn text_of(&self) -> String {
        self.text()
    }
}

/// A struct whose fields are the columns of a kind of CSV row, in order (each documented), and
/// its [`Row`] implementation.
macro_rules! csv_row {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $($(#[$fmeta:meta])* pub $field:ident: $ty:ty,)+
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Debug, Default, PartialEq)]
        pub struct $name {
            $($(#[$fmeta])* pub $field: $ty,)+
        }

        impl Row for $name {
            const COLUMNS: &'static [&'static str] = &[$(stringify!($field)),+];
            const NUMERIC: &'static [bool] = &[$(<$ty as Cell>::NUMERIC),+];

            fn cells(&self) -> Vec<&dyn CellDyn> {
                vec![$(&self.$field),+]
            }
        }
    };
}

csv_row! {
    /// One point of a distribution (or of an open road's density profile): `P(x)` of a series.
    pub struct DistributionRow {
        /// The series' label.
        pub series: String,
        /// `mc` or the theory's word.
        pub source: &'static str,
        /// What the distribution is of.
        pub observable: &'static str,
        /// The model's word.
        pub model: &'static str,
        /// Largest speed.
        pub vmax: u32,
        /// Braking probability (none for the ASEP).
        pub p: Option<f64>,
        /// The series' density (none for an open road without an exact bulk density).
        pub density: Option<f64>,
        /// Ring length (none for an infinite ring's theory).
        pub length: Option<u64>,
        /// The value (a density profile: the site).
        pub x: u64,
        /// `P(x)`.
        pub probability: f64,
        /// Its standard error (0 for theory).
        pub stderr: f64,
    }
}

csv_row! {
    /// One point of a sweep: a Monte Carlo grid point (`source = mc`) or a point of a theory
    /// line (no errors, ring or drift).
    pub struct SweepRow {
        /// `mc` or the theory's word.
        pub source: &'static str,
        /// A theory line's cluster size.
        pub n: Option<u32>,
        /// The model's word.
        pub model: &'static str,
        /// Largest speed.
        pub vmax: u32,
        /// Braking probability.
        pub p: Option<f64>,
        /// Density (an open road's in its window).
        pub density: f64,
        /// Ring length.
        pub length: Option<u64>,
        /// Vehicles on the ring.
        pub vehicles: Option<u64>,
        /// Flux.
        pub flux: f64,
        /// Its standard error.
        pub flux_stderr: Option<f64>,
        /// Fraction of vehicles at speed 0.
        pub jammed_fraction: f64,
        /// Its standard error.
        pub jammed_fraction_stderr: Option<f64>,
        /// Significant peaks of the gap distribution in `0..=x_max`.
        pub peaks: usize,
        /// Where they are, `;`-separated.
        pub peak_positions: String,
        /// The local maximum second in prominence.
        pub second_peak_x: Option<u64>,
        /// Its prominence.
        pub second_peak_prominence: Option<f64>,
        /// The prominence's standard error.
        pub second_peak_prominence_stderr: Option<f64>,
        /// The flux of the second half of the measurement minus the first.
        pub flux_drift: Option<f64>,
        /// Its standard error.
        pub flux_drift_stderr: Option<f64>,
        /// The exact flux of the point's own ring (NaSch `vmax = 1`).
        pub exact_ring_flux: Option<f64>,
        /// The share of the gap distribution in `0..=x_max`: below
        /// [`crate::sweep::MIN_MASS_IN_RANGE`] the point's regime is undecided.
        pub mass_in_range: Option<f64>,
    }
}

csv_row! {
    /// One step of a space-time diagram: `cells` has one character per site of the window.
    pub struct SpaceTimeRow {
        /// The series' label.
        pub series: String,
        /// The model's word.
        pub model: &'static str,
        /// Largest speed.
        pub vmax: u32,
        /// Braking probability.
        pub p: Option<f64>,
        /// Density.
        pub density: f64,
        /// Ring length.
        pub length: u64,
        /// The window's first site.
        pub first_site: u64,
        /// The step, `1..=steps`.
        pub t: u64,
        /// `.` for an empty site, else the vehicle's speed in base 36.
        pub cells: String,
    }
}

csv_row! {
    /// The columns of a panel with a slow-to-start model or a prepared start, after the others.
    pub struct StartCells {
        /// The slow-to-start model's braking at rest.
        pub p0: Option<f64>,
        /// The start (none for a theory).
        pub initial: Option<&'static str>,
    }
}

csv_row! {
    /// The columns of a panel with an open road, after all others.
    pub struct OpenCells {
        /// Entry probability.
        pub alpha: Option<f64>,
        /// Exit probability.
        pub beta: Option<f64>,
        /// The bulk window's first site (a Monte Carlo road's).
        pub first_site: Option<u64>,
        /// Sites in the window.
        pub sites: Option<u64>,
    }
}

csv_row! {
    /// The columns of a panel some of whose series change its first zone or run without the
    /// zones, after all others: the first zone as the row's run has it (empty cells for a run
    /// without zones, a theory, or a value the zone leaves to the road).
    pub struct ZoneCells {
        /// The first zone's braking probability.
        pub zone_p: Option<f64>,
        /// Its sites.
        pub zone_sites: Option<u64>,
        /// Its largest speed.
        pub zone_vmax: Option<u32>,
    }
}

csv_row! {
    /// The columns of a panel with a road of several lanes, after all others (empty cells for
    /// a series of one lane or a theory). Lanes are numbered from 1, the right-hand lane.
    pub struct LaneCells {
        /// Lanes of the road.
        pub lanes: Option<u32>,
        /// The lane the row's histogram is of (empty: the whole road).
        pub lane: Option<u32>,
        /// The lane-change rule.
        pub lane_rule: Option<&'static str>,
        /// The lane-change probability.
        pub p_change: Option<f64>,
        /// Whether a vehicle may pass on the right (`true`, `false`).
        pub pass_on_right: Option<&'static str>,
        /// Lane changes per vehicle per step.
        pub lane_change_rate: Option<f64>,
        /// Its standard error.
        pub lane_change_rate_stderr: Option<f64>,
        /// Each lane's share of the vehicles, lane 1 first, `;`-separated.
        pub lane_shares: String,
        /// Their standard errors.
        pub lane_share_stderrs: String,
        /// Each lane's flux over its own sites, `;`-separated.
        pub lane_fluxes: String,
        /// Their standard errors.
        pub lane_flux_stderrs: String,
    }
}

csv_row! {
    /// The columns of a panel with slow vehicles, after all others (empty cells for a series
    /// of one kind or a theory): the slow vehicles, the kind the row is of, and each kind's
    /// mean speed and share of the flux (`fast`: the road's own vehicles).
    pub struct KindCells {
        /// Fraction of the vehicles that are slow.
        pub slow_fraction: Option<f64>,
        /// Their largest speed.
        pub slow_vmax: Option<u32>,
        /// Their braking probability (empty: the road's).
        pub slow_p: Option<f64>,
        /// The kind the row's histogram and scalars are of (empty: all vehicles).
        pub vehicles: Option<&'static str>,
        /// The road's own vehicles' mean speed.
        pub speed_fast: Option<f64>,
        /// Its standard error.
        pub speed_fast_stderr: Option<f64>,
        /// The slow vehicles' mean speed.
        pub speed_slow: Option<f64>,
        /// Its standard error.
        pub speed_slow_stderr: Option<f64>,
        /// The road's own vehicles' share of the flux.
        pub flux_fast: Option<f64>,
        /// Its standard error.
        pub flux_fast_stderr: Option<f64>,
        /// The slow vehicles' share of the flux.
        pub flux_slow: Option<f64>,
        /// Its standard error.
        pub flux_slow_stderr: Option<f64>,
    }
}

/// One row of a table: its own columns, then the optional groups.
#[derive(Clone, Debug, PartialEq)]
pub struct Line<R> {
    /// The row's own columns.
    pub row: R,
    /// The start columns.
    pub start: StartCells,
    /// The open-road columns.
    pub open: OpenCells,
    /// The zone columns.
    pub zone: ZoneCells,
    /// The lane columns.
    pub lanes: LaneCells,
    /// The columns of two kinds of vehicles.
    pub kinds: KindCells,
}

/// A CSV table of rows of kind `R`, with the optional column groups it has: the start columns
/// only if some series needs them, the open-road ones only with an open road, so that every
/// other panel's columns stay as they are.
#[derive(Clone, Debug, PartialEq)]
pub struct Table<R> {
    /// The rows, in order.
    pub lines: Vec<Line<R>>,
    /// Whether the table has the [`StartCells`] columns.
    pub start: bool,
    /// Whether it has the [`OpenCells`] columns.
    pub open: bool,
    /// Whether it has the [`ZoneCells`] columns.
    pub zone: bool,
    /// Whether it has the [`LaneCells`] columns.
    pub lanes: bool,
    /// Whether it has the [`KindCells`] columns.
    pub kinds: bool,
}

/// A column of a table, as the Python package hands it over.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    /// Numbers, NaN for an empty cell.
    Numbers(Vec<f64>),
    /// Text.
    Text(Vec<String>),
}

impl<R: Row> Table<R> {
    /// Each line's cells with the groups the table has, and the column names and kinds.
    fn layout(&self) -> Vec<(&'static str, bool)> {
        let mut cols: Vec<(&'static str, bool)> = R::COLUMNS
            .iter()
            .copied()
            .zip(R::NUMERIC.iter().copied())
            .collect();
        if self.start {
            cols.extend(
                StartCells::COLUMNS
                    .iter()
                    .copied()
                    .zip(StartCells::NUMERIC.iter().copied()),
            );
        }
        if self.open {
            cols.extend(
                OpenCells::COLUMNS
                    .iter()
                    .copied()
                    .zip(OpenCells::NUMERIC.iter().copied()),
            );
        }
        if self.zone {
            cols.extend(
                ZoneCells::COLUMNS
                    .iter()
                    .copied()
                    .zip(ZoneCells::NUMERIC.iter().copied()),
            );
        }
        if self.lanes {
            cols.extend(
                LaneCells::COLUMNS
                    .iter()
                    .copied()
                    .zip(LaneCells::NUMERIC.iter().copied()),
            );
        }
        if self.kinds {
            cols.extend(
                KindCells::COLUMNS
                    .iter()
                    .copied()
                    .zip(KindCells::NUMERIC.iter().copied()),
            );
        }
        cols
    }

    fn cells<'a>(&self, line: &'a Line<R>) -> Vec<&'a dyn CellDyn> {
        let mut cells = line.row.cells();
        if self.start {
            cells.extend(line.start.cells());
        }
        if self.open {
            cells.extend(line.open.cells());
        }
        if self.zone {
            cells.extend(line.zone.cells());
        }
        if self.lanes {
            cells.extend(line.lanes.cells());
        }
        if self.kinds {
            cells.extend(line.kinds.cells());
        }
        cells
    }

    /// The CSV text: the header, then one line per row.
    pub fn csv(&self) -> String {
        let names: Vec<&str> = self.layout().iter().map(|c| c.0).collect();
        let mut out = names.join(",");
        out.push('\n');
        for line in &self.lines {
            for (i, cell) in self.cells(line).into_iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                cell.write_to(&mut out);
            }
            out.push('\n');
        }
        out
    }

    /// The table by columns, in order.
    pub fn columns(&self) -> Vec<(&'static str, Column)> {
        let layout = self.layout();
        let rows: Vec<Vec<&dyn CellDyn>> = self.lines.iter().map(|l| self.cells(l)).collect();
        layout
            .iter()
            .enumerate()
            .map(|(j, &(name, numeric))| {
                let column = if numeric {
                    Column::Numbers(
                        rows.iter()
                            .map(|r| r[j].number_of().unwrap_or(f64::NAN))
                            .collect(),
                    )
                } else {
                    Column::Text(rows.iter().map(|r| r[j].text_of()).collect())
                };
                (name, column)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_cells_and_columns_come_from_one_definition() {
        let line = |x: u64, p: f64| Line {
            row: DistributionRow {
                series: "c = 0.1, \"a\"".into(),
                source: "mc",
                observable: "gap",
                model: "nasch",
                vmax: 5,
                p: Some(0.5),
                density: None,
                length: Some(100),
                x,
                probability: p,
                stderr: 0.0,
            },
            start: StartCells::default(),
            open: OpenCells::default(),
            zone: ZoneCells::default(),
            lanes: LaneCells::default(),
            kinds: KindCells::default(),
        };
        let t = Table {
            lines: vec![line(0, 0.25), line(1, 0.1)],
            start: true,
            open: false,
            zone: false,
            lanes: false,
            kinds: false,
        };
        let csv = t.csv();
        let mut lines = csv.lines();
        assert_eq!(
            lines.next(),
            Some("series,source,observable,model,vmax,p,density,length,x,probability,stderr,p0,initial")
        );
        assert_eq!(
            lines.next(),
            Some("\"c = 0.1, \"\"a\"\"\",mc,gap,nasch,5,0.5,,100,0,0.25,0,,")
        );
        let cols = t.columns();
        assert_eq!(cols.len(), 13);
        assert_eq!(cols[9], ("probability", Column::Numbers(vec![0.25, 0.1])));
        let Column::Numbers(density) = &cols[6].1 else {
            panic!("density is numeric")
        };
        assert!(density.iter().all(|d| d.is_nan()));
        assert_eq!(cols[12].1, Column::Text(vec![String::new(), String::new()]));
    }
}

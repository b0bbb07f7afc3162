//! What the examples share: the canonical designs of benches/canonical_designs.csv.

use islider_core::batch::parallel::Designs;
use islider_core::model::params::FIELDS;
use islider_core::Params;

/// The CSV's columns (a header of Params field names, then one design a row).
pub fn canonical_columns() -> (Vec<usize>, Vec<Vec<f64>>) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../benches/canonical_designs.csv"
    );
    let text = std::fs::read_to_string(path).expect("benches/canonical_designs.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); header.len()];
    for line in lines.filter(|l| !l.trim().is_empty()) {
        for (j, v) in line.split(',').enumerate() {
            cols[j].push(v.trim().parse().expect("number"));
        }
    }
    let fields = header
        .iter()
        .map(|h| FIELDS.iter().position(|f| f == h).expect("a Params field"))
        .collect();
    (fields, cols)
}

/// The first `n` canonical designs (all if fewer; a part of the sweep for
/// profiling runs under callgrind) over the paper's defaults.
pub fn first_designs<'a>(fields: &[usize], cols: &'a [Vec<f64>], n: usize) -> Designs<'a> {
    let len = n.min(cols[0].len());
    Designs {
        base: Params::default(),
        columns: fields
            .iter()
            .copied()
            .zip(cols.iter().map(|c| &c[..len]))
            .collect(),
        len,
    }
}

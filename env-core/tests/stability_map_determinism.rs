//! The stability map is deterministic: the same sweep twice, and on rayon pools of 1 and 2
//! threads, gives bit-identical cells in the same order (each cell is independent and seeded
//! by its index).

use env_core::prelude::*;

fn spec(method: Method) -> MapSpec {
    MapSpec {
        base: Params { joint_contact: 0.0, ..Params::default() },
        ei: vec![7.65e-4, 1.22e-3],
        k_d: vec![0.003],
        freq_hz: vec![6.0, 7.0],
        // Determinism, not physics: the planar default step is enough and 4× faster.
        dt_s: PlanarConfig::DEFAULT_DT_S,
        options: FloquetOptions {
            method,
            transient_periods: 8,
            shooting: ShootingOptions { check_factor: None, ..ShootingOptions::default() },
            ..FloquetOptions::default()
        },
        ..MapSpec::default()
    }
}

#[cfg(feature = "parallel")]
fn on_threads(n: usize, spec: &MapSpec) -> StabilityMap {
    rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap().install(|| stability_map(spec).unwrap())
}

#[test]
fn the_same_sweep_twice_is_identical() {
    let s = spec(Method::Lstsq);
    assert_eq!(bits(&stability_map(&s).unwrap()), bits(&stability_map(&s).unwrap()));
}

/// A cell as text and bit patterns.
type CellBits = (String, u64, Vec<(u64, u64)>);

/// Bit-level equality, NaN included (a missing max|λ| is NaN).
fn bits(map: &StabilityMap) -> Vec<CellBits> {
    map.cells
        .iter()
        .map(|c| {
            let l = c.multipliers.iter().map(|l| (l.re.to_bits(), l.im.to_bits())).collect();
            (
                format!("{:?} {:?} {:?}", c.classification, c.settling_time_s, c.measured_settling_s),
                c.max_abs.to_bits(),
                l,
            )
        })
        .collect()
}

#[cfg(feature = "parallel")]
#[test]
fn one_and_two_threads_give_identical_maps() {
    for method in [Method::Shooting, Method::Lstsq] {
        let s = spec(method);
        let one = on_threads(1, &s);
        let two = on_threads(2, &s);
        assert_eq!(bits(&one), bits(&two), "{method:?}");
        assert_eq!(bits(&two), bits(&on_threads(2, &s)), "{method:?}: repeatable");
        assert_eq!(one.cells.len(), 4);
        // Cells come in the documented order: EI outer, frequency inner.
        let order: Vec<(f64, f64)> = one.cells.iter().map(|c| (c.ei, c.freq_hz)).collect();
        assert_eq!(order, vec![(7.65e-4, 6.0), (7.65e-4, 7.0), (1.22e-3, 6.0), (1.22e-3, 7.0)]);
    }
}

#[test]
fn a_cell_equals_its_single_analysis() {
    let s = spec(Method::Shooting);
    let map = stability_map(&s).unwrap();
    let cell = env_core::analysis::stability_map::analyse_cell(&s, 1.22e-3, 0.003, 7.0, 3).unwrap();
    assert_eq!(map.cell(1, 0, 1), &cell);
}

#[test]
fn an_empty_axis_is_an_error_naming_it() {
    let s = MapSpec { k_d: vec![], ..spec(Method::Shooting) };
    assert!(matches!(stability_map(&s), Err(ModelError::InvalidOption { name, .. }) if name == "k_d"));
}

//! Space–time windows: every vehicle is drawn once per row, each one where its recorded move
//! took it, the same params give the same window, and a bad window is an error.

use nasch_core::{space_time, Initial, Model, RunParams, SpaceTime};

fn params(model: Model, length: u64, vehicles: u64) -> RunParams {
    RunParams {
        model,
        length,
        vehicles,
        warmup: 500,
        steps: 10,
        sample_every: 10,
        seed: 5,
        stream: 3,
        detectors: None,
        initial: Initial::Random,
        boundary: nasch_core::Boundary::Ring,
        zones: Vec::new(),
        observe: Default::default(),
        lanes: Default::default(),
        slow_vehicles: None,
    }
}

#[test]
fn vehicles_are_conserved_and_move_by_their_speed() {
    for model in [
        Model::Nasch { vmax: 5, p: 0.5 },
        Model::Nasch { vmax: 1, p: 0.25 },
    ] {
        let w = space_time(&params(model, 300, 60), 0, 300, 200).unwrap();
        for t in 0..w.steps {
            let row = w.row(t);
            assert_eq!(row.iter().filter(|&&c| c != SpaceTime::EMPTY).count(), 60);
            if t == 0 {
                continue;
            }
            let prev = w.row(t - 1);
            for (x, &v) in row.iter().enumerate() {
                if v == SpaceTime::EMPTY {
                    continue;
                }
                let from = (x + 300 - v as usize) % 300;
                assert_ne!(
                    prev[from],
                    SpaceTime::EMPTY,
                    "{model:?}: t = {t}, x = {x}, v = {v}"
                );
            }
        }
        assert_eq!(w, space_time(&params(model, 300, 60), 0, 300, 200).unwrap());
    }
    // The ASEP: 0/1 speeds, conserved vehicles.
    let w = space_time(&params(Model::Asep, 100, 30), 10, 50, 20).unwrap();
    assert!(w.cells.iter().all(|&c| c <= 1 || c == SpaceTime::EMPTY));
}

#[test]
fn a_window_larger_than_the_ring_or_memory_is_refused() {
    let p = params(Model::Nasch { vmax: 5, p: 0.5 }, 1000, 100);
    for (first, sites, steps, why) in [
        (0, 1001, 10, "larger than the ring"),
        (900, 200, 10, "larger than the ring"),
        (0, 0, 10, "at least one site"),
        (0, 1000, 1 << 20, "bytes"),
    ] {
        let e = space_time(&p, first, sites, steps).unwrap_err();
        assert_eq!(e.field, "space_time");
        assert!(e.message.contains(why), "{e}");
    }
}

/// On a road with zones the window is in the road's own sites: deep inside a speed-limit zone
/// (more than the road's vmax past its entrance, where every vehicle started its move inside
/// it) no speed exceeds the zone's vmax, outside it they do.
#[test]
fn a_road_with_zones_is_drawn_at_its_own_sites() {
    let mut p = params(Model::Nasch { vmax: 5, p: 0.25 }, 400, 60);
    p.zones = vec![nasch_core::Zone {
        first_site: 101,
        sites: 100,
        p: None,
        vmax: Some(2),
    }];
    let w = space_time(&p, 0, 400, 300).unwrap();
    let (mut inside, mut outside) = (0u8, 0u8);
    for t in 0..w.steps {
        for (x, &v) in w.row(t).iter().enumerate() {
            if v == SpaceTime::EMPTY {
                continue;
            }
            // 0-based sites 100..=199 are the zone's 101..=200.
            if (105..200).contains(&x) {
                inside = inside.max(v);
            } else if !(100..205).contains(&x) {
                outside = outside.max(v);
            }
        }
    }
    assert_eq!((inside, outside), (2, 5));
    // The same windows from the same params.
    assert_eq!(space_time(&p, 0, 400, 300).unwrap(), w);
}

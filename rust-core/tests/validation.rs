//! Malformed hierarchies are rejected with a message naming level, patch and rule.

use samr::model::{Centering, HierarchyBuilder, IndexBox, Samples};
use samr::Error;

fn bx(lo: [i64; 3], hi: [i64; 3]) -> IndexBox {
    IndexBox::new(lo, hi)
}

/// Two levels, ratio 2: level 0 is 8³, level 1 one patch; `f` may spoil it.
fn two_levels(fine: IndexBox) -> HierarchyBuilder {
    let mut b = HierarchyBuilder::new([0.0; 3]);
    b.add_level([1.0; 3], [1; 3]);
    b.add_patch(0, bx([0; 3], [7; 3])).unwrap();
    b.add_level([0.5; 3], [2; 3]);
    b.add_patch(1, fine).unwrap();
    b
}

fn err_of(b: HierarchyBuilder) -> String {
    match b.build() {
        Ok(_) => panic!("malformed hierarchy was accepted"),
        Err(e) => e.to_string(),
    }
}

/// The error of field `name` of a hierarchy that builds: a field whose arrays fail their
/// checks is rejected on its own, and the rest of the hierarchy stays usable.
fn field_err_of(b: HierarchyBuilder, name: &str) -> String {
    let h = b.build().expect("a bad field must not fail the build");
    assert!(h.fields().iter().all(|f| f.name != name), "{name} was kept");
    assert_eq!(h.rejected_fields().len(), 1);
    assert_eq!(h.rejected_fields()[0].0, name);
    match h.field(name) {
        Ok(_) => panic!("malformed field {name} was accepted"),
        Err(e) => {
            assert!(matches!(e, Error::InvalidField(_)), "{e:?}");
            e.to_string()
        }
    }
}

#[test]
fn well_formed_hierarchy_builds() {
    let h = two_levels(bx([2; 3], [9; 3])).build().unwrap();
    assert_eq!(h.num_patches(), 2);
    assert_eq!(h.leaf_cell_count(), 512 - 64 + 512);
}

#[test]
fn empty_hierarchy() {
    let e = err_of(HierarchyBuilder::new([0.0; 3]));
    assert!(e.contains("empty"), "{e}");
    let mut b = HierarchyBuilder::new([0.0; 3]);
    b.add_level([1.0; 3], [1; 3]);
    assert!(err_of(b).contains("level 0 has no patches"));
}

#[test]
fn overlapping_patches_on_a_level() {
    let mut b = two_levels(bx([0; 3], [3; 3]));
    b.add_patch(1, bx([2, 2, 2], [5, 5, 5])).unwrap();
    let e = err_of(b);
    assert!(e.contains("level 1") && e.contains("overlap"), "{e}");
}

#[test]
fn box_not_aligned_to_ratio() {
    let e = err_of(two_levels(bx([1, 0, 0], [4, 3, 3])));
    assert!(
        e.contains("level 1, patch 0") && e.contains("not aligned"),
        "{e}"
    );
    // Unaligned siblings that complete each other's coarse cells are fine (VTK test data).
    let mut b = two_levels(bx([0, 0, 0], [2, 3, 3]));
    b.add_patch(1, bx([3, 0, 0], [3, 3, 3])).unwrap();
    assert!(b.build().is_ok());
}

#[test]
fn fine_patch_outside_coarser_level() {
    let e = err_of(two_levels(bx([10, 0, 0], [17, 3, 3])));
    assert!(
        e.contains("level 1, patch 0") && e.contains("not covered by level 0"),
        "{e}"
    );
}

#[test]
fn bad_ratio_and_spacing() {
    let mut b = HierarchyBuilder::new([0.0; 3]);
    b.add_level([1.0; 3], [1; 3]);
    b.add_patch(0, bx([0; 3], [7; 3])).unwrap();
    b.add_level([0.5; 3], [0, 2, 2]);
    b.add_patch(1, bx([0; 3], [1; 3])).unwrap();
    assert!(err_of(b).contains("ratio"));
    let mut b = HierarchyBuilder::new([0.0; 3]);
    b.add_level([1.0; 3], [1; 3]);
    b.add_patch(0, bx([0; 3], [7; 3])).unwrap();
    b.add_level([0.25; 3], [2; 3]);
    b.add_patch(1, bx([0; 3], [1; 3])).unwrap();
    let e = err_of(b);
    assert!(
        e.contains("level 1") && e.contains("inconsistent with ratio"),
        "{e}"
    );
    let mut b = HierarchyBuilder::new([0.0; 3]);
    b.add_level([f64::NAN, 1.0, 1.0], [1; 3]);
    b.add_patch(0, bx([0; 3], [7; 3])).unwrap();
    assert!(err_of(b).contains("spacing"));
    let mut b = HierarchyBuilder::new([0.0, f64::INFINITY, 0.0]);
    b.add_level([1.0; 3], [1; 3]);
    b.add_patch(0, bx([0; 3], [7; 3])).unwrap();
    assert!(err_of(b).contains("origin"));
    let mut b = HierarchyBuilder::new([0.0; 3]);
    assert!(matches!(
        b.add_patch(3, bx([0; 3], [1; 3])),
        Err(Error::InvalidHierarchy(_))
    ));
}

#[test]
fn array_length_and_values() {
    let mut b = two_levels(bx([0; 3], [3; 3]));
    let f = b.add_field("rho", Centering::Cell);
    b.set_samples(
        f,
        0,
        0,
        bx([0; 3], [7; 3]),
        Samples::from_f32(vec![1.0; 512]),
    )
    .unwrap();
    b.set_samples(
        f,
        1,
        0,
        bx([0; 3], [3; 3]),
        Samples::from_f32(vec![1.0; 63]),
    )
    .unwrap();
    let e = field_err_of(b, "rho");
    assert!(
        e.contains("'rho'") && e.contains("level 1, patch 0") && e.contains("63"),
        "{e}"
    );

    let mut b = two_levels(bx([0; 3], [3; 3]));
    let f = b.add_field("v", Centering::Vertex);
    b.set_samples(
        f,
        0,
        0,
        bx([0; 3], [7; 3]),
        Samples::from_f64(vec![1.0; 729]),
    )
    .unwrap();
    let mut vals = vec![1.0; 125];
    vals[17] = f64::NAN;
    b.set_samples(f, 1, 0, bx([0; 3], [3; 3]), Samples::from_f64(vals))
        .unwrap();
    let e = field_err_of(b, "v");
    assert!(e.contains("sample 17 is not finite"), "{e}");

    let mut b = two_levels(bx([0; 3], [3; 3]));
    let f = b.add_field("v", Centering::Vertex);
    b.set_samples(
        f,
        0,
        0,
        bx([0; 3], [7; 3]),
        Samples::from_f64(vec![1.0; 729]),
    )
    .unwrap();
    assert!(field_err_of(b, "v").contains("level 1, patch 0 has no samples"));
}

#[test]
fn a_bad_field_leaves_the_others_usable() {
    let mut b = two_levels(bx([0; 3], [3; 3]));
    let bad = b.add_field("bad", Centering::Cell);
    let good = b.add_field("good", Centering::Cell);
    let mut vals = vec![1.0; 512];
    vals[3] = f64::INFINITY;
    b.set_samples(bad, 0, 0, bx([0; 3], [7; 3]), Samples::from_f64(vals))
        .unwrap();
    b.set_samples(
        bad,
        1,
        0,
        bx([0; 3], [3; 3]),
        Samples::from_f64(vec![1.0; 64]),
    )
    .unwrap();
    b.set_samples(
        good,
        0,
        0,
        bx([0; 3], [7; 3]),
        Samples::from_f64(vec![2.0; 512]),
    )
    .unwrap();
    b.set_samples(
        good,
        1,
        0,
        bx([0; 3], [3; 3]),
        Samples::from_f64(vec![3.0; 64]),
    )
    .unwrap();
    let h = b.build().unwrap();
    assert_eq!(h.fields().len(), 1);
    assert_eq!(h.field("good").unwrap().range(), (2.0, 3.0));
    let e = h.field("bad").unwrap_err().to_string();
    assert!(
        e.contains("'bad'") && e.contains("level 0, patch 0") && e.contains("sample 3"),
        "{e}"
    );
    // An unknown name lists the usable fields only.
    let e = h.field("nope").unwrap_err().to_string();
    assert!(e.contains("available: good)"), "{e}");
}

#[test]
fn ghost_layers_are_stripped() {
    // Level-1 samples span one ghost layer around the patch; only the patch's cells remain.
    let mut b = two_levels(bx([2; 3], [5; 3]));
    let f = b.add_field("c", Centering::Cell);
    let g = b.add_field("v", Centering::Vertex);
    b.set_samples(
        f,
        0,
        0,
        bx([0; 3], [7; 3]),
        Samples::from_f64(vec![0.0; 512]),
    )
    .unwrap();
    b.set_samples(
        g,
        0,
        0,
        bx([0; 3], [7; 3]),
        Samples::from_f64(vec![0.0; 729]),
    )
    .unwrap();
    let ghost = bx([1; 3], [6; 3]);
    let cells: Vec<f64> = ghost
        .cells()
        .map(|c| (c[0] + 10 * c[1] + 100 * c[2]) as f64)
        .collect();
    let vb = bx([1; 3], [7; 3]);
    let verts: Vec<f64> = vb
        .cells()
        .map(|c| (c[0] + 10 * c[1] + 100 * c[2]) as f64)
        .collect();
    b.set_samples(f, 1, 0, ghost, Samples::from_f64(cells))
        .unwrap();
    b.set_samples(g, 1, 0, ghost, Samples::from_f64(verts))
        .unwrap();
    let h = b.build().unwrap();
    let c = &h.field("c").unwrap().data[1];
    assert_eq!(c.len(), 64);
    assert_eq!(c.get(0), 222.0);
    assert_eq!(c.get(63), 555.0);
    let v = &h.field("v").unwrap().data[1];
    assert_eq!(v.len(), 125);
    assert_eq!(v.get(0), 222.0);
    assert_eq!(v.get(124), 666.0);
    assert!(h.field("nope").unwrap_err().to_string().contains("'nope'"));
    // Samples that do not contain the patch box are an error, not a silent crop.
    let mut b = two_levels(bx([2; 3], [5; 3]));
    let f = b.add_field("c", Centering::Cell);
    b.set_samples(
        f,
        0,
        0,
        bx([0; 3], [7; 3]),
        Samples::from_f64(vec![0.0; 512]),
    )
    .unwrap();
    b.set_samples(
        f,
        1,
        0,
        bx([3; 3], [5; 3]),
        Samples::from_f64(vec![0.0; 27]),
    )
    .unwrap();
    assert!(field_err_of(b, "c").contains("does not contain the patch box"));
}

/// Found by the fuzz targets (tools/fuzz.sh): a box whose extent does not fit in 64 bits
/// (`hi − lo + 1` wrapped to a negative extent in release builds, so that the box counted 0
/// cells without being empty, and the macro-cell ranges of its samples indexed out of
/// bounds), and ratios whose product overflows, are refused by the build.
#[test]
fn boxes_and_ratios_beyond_the_index_range() {
    for (lo, hi) in [
        ([0, 0, -(1 << 62)], [3, 3, i64::MAX]),
        ([0, 0, i64::MIN], [3, 3, 0]),
        ([0, 0, 0], [3, 3, 1 << 53]),
    ] {
        let mut b = HierarchyBuilder::new([0.0; 3]);
        b.add_level([1.0; 3], [1; 3]);
        b.add_patch(0, bx(lo, hi)).unwrap();
        let f = b.add_field("v", Centering::Vertex);
        b.set_samples(f, 0, 0, bx(lo, hi), Samples::from_f64(vec![0.0; 4]))
            .unwrap();
        assert!(err_of(b).contains("index range"));
    }
    // 2⁴⁰ × 2⁴⁰ overflows; each ratio alone is fine.
    let mut b = HierarchyBuilder::new([0.0; 3]);
    let mut h = 1.0;
    for l in 0..3 {
        b.add_level([h; 3], [1 << 40; 3]);
        b.add_patch(l, bx([0; 3], [1; 3])).unwrap();
        h /= (1u64 << 40) as f64;
    }
    assert!(err_of(b).contains("index range"));
    // A ghost box beyond the index range fails its field only.
    let mut b = two_levels(bx([0; 3], [3; 3]));
    let f = b.add_field("c", Centering::Cell);
    b.set_samples(
        f,
        0,
        0,
        bx([0; 3], [7; 3]),
        Samples::from_f64(vec![0.0; 512]),
    )
    .unwrap();
    let ghost = bx([i64::MIN, 0, 0], [i64::MAX, 3, 3]);
    b.set_samples(f, 1, 0, ghost, Samples::from_f64(vec![0.0; 64]))
        .unwrap();
    assert!(field_err_of(b, "c").contains("does not fit in 64 bits"));
}

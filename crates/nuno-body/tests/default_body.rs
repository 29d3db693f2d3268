//! The committed default body (`testdata/body/female.nbody`, built by `cargo xtask
//! assets` from PyPI `anny==0.6.2`) is the same body the shared data builds.

use nuno_body::format;
use nuno_body::mpfb::{MpfbSource, load_mpfb};

#[test]
fn committed_default_body_matches_the_shared_mpfb_build() {
    let committed = format::read(&nuno_testkit::testdata("body/female.nbody")).expect("reads");
    let built = load_mpfb(&MpfbSource::female_cmu(&nuno_testkit::shared_data("body/hm08-mpfb2"))).expect("builds");
    assert_eq!(committed.skeleton.names(), built.skeleton.names());
    assert_eq!(committed.skin.rest.positions, built.skin.rest.positions, "bit-identical shape");
    assert_eq!(committed.skin.rest.faces, built.skin.rest.faces);
    assert_eq!(committed.skin.joints, built.skin.joints);
    for (a, b) in committed.skeleton.rest_global().iter().zip(built.skeleton.rest_global()) {
        assert_eq!(a.translation, b.translation);
    }
    let source = std::fs::read_to_string(nuno_testkit::testdata("body/SOURCE.md")).expect("SOURCE.md");
    assert!(source.contains("anny==0.6.2") && source.contains("CC0"), "recipe and licence recorded");
    assert!(nuno_testkit::testdata("body/LICENSE.md").exists());
}

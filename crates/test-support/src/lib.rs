//! What the tests of the dfacs crates share.

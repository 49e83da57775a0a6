# Linux runs the whole of .ci/run (formatting, lints, the core alone and for wasm32, the
# Windows cross-check, the package and its unpacked tests, actionlint); macOS and Windows
# build and test natively.
name: ci

on:
  push:
    branches: [main]
  pull_request:

permissions:
  contents: read

jobs:
  linux:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v5
      - uses: dtolnay/rust-toolchain@stable
        with:
          components: rustfmt, clippy
      - run: bash .ci/run
        env:
          CI: "true"

  native:
    strategy:
      fail-fast: false
      matrix:
        os: [macos-latest, windows-latest]
    runs-on: ${{ matrix.os }}
    steps:
      - uses: actions/checkout@v5
      - uses: dtolnay/rust-toolchain@stable
      - run: cargo test --locked
        env:
          CI: "true"

# Deploys the playground's static build to GitHub Pages once `web/` exists; until then the
# steps are skipped (`hashFiles` is not allowed in a job's `if`).
name: pages

on:
  push:
    branches: [main]
  workflow_dispatch:

permissions:
  contents: read
  pages: write
  id-token: write

concurrency:
  group: pages
  cancel-in-progress: false

jobs:
  deploy:
    runs-on: ubuntu-latest
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - uses: actions/checkout@v5
      - id: web
        run: test -f web/package.json && echo "exists=true" >> "$GITHUB_OUTPUT" || true
      - if: steps.web.outputs.exists == 'true'
        uses: dtolnay/rust-toolchain@stable
        with:
          targets: wasm32-unknown-unknown
      - if: steps.web.outputs.exists == 'true'
        uses: actions/setup-node@v5
        with:
          node-version: 20
      - if: steps.web.outputs.exists == 'true'
        name: build the playground
        working-directory: web
        run: |
          npm ci
          npm run build
      - if: steps.web.outputs.exists == 'true'
        uses: actions/upload-pages-artifact@v4
        with:
          path: web/dist
      - if: steps.web.outputs.exists == 'true'
        id: deployment
        uses: actions/deploy-pages@v5

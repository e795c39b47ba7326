# GitHub Actions, class-wide: in the course's own grading repository. class.txt lists the students'
# repositories (owner/name), one per line; each becomes a job of a matrix, graded apart, and a last job joins
# their results into one summary, as `phonglab grade class/*` would have written it. A token with read access
# to the students' repositories is the secret CLASS_TOKEN.
name: grade the class
on: workflow_dispatch
jobs:
  list:
    runs-on: ubuntu-latest
    outputs:
      students: ${{ steps.read.outputs.students }}
    steps:
      - uses: actions/checkout@v4
      - id: read
        run: echo "students=$(jq -R -s -c 'split("\n") | map(select(length > 0))' class.txt)" >> "$GITHUB_OUTPUT"
  grade:
    needs: list
    runs-on: ubuntu-latest
    container: IMAGE
    strategy:
      fail-fast: false
      matrix:
        student: ${{ fromJson(needs.list.outputs.students) }}
    env:
      STUDENT: ${{ matrix.student }}
    steps:
      - uses: actions/checkout@v4
        with:
          repository: ${{ matrix.student }}
          token: ${{ secrets.CLASS_TOKEN }}
          path: submission
      - name: grade
        run: phonglab grade submission --out "report/$(echo "$STUDENT" | tr / -)" --json "results/$(echo "$STUDENT" | tr / -).json" || true
      - uses: actions/upload-artifact@v4
        with:
          name: results-${{ strategy.job-index }}
          path: |
            results
            report
  summary:
    needs: grade
    runs-on: ubuntu-latest
    container: IMAGE
    steps:
      - uses: actions/download-artifact@v4
        with:
          pattern: results-*
          merge-multiple: true
      - name: join
        run: phonglab grade --summary results/*.json --out summary --junit summary/junit.xml --json summary/results.json
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: class-summary
          path: summary

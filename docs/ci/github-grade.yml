# GitHub Actions (GitHub Classroom): .github/workflows/grade.yml in the course's template repository, so that
# every student's copy grades itself on each push. The job runs in the grading image (Containerfile), grades
# the repository as the student pushed it, keeps the report folder as an artifact and shows the JUnit file's
# states as tests. Replace IMAGE with where the course pushed tools/scripts/course/container.sh's image.
name: grade lab 08
on: [push]
jobs:
  grade:
    runs-on: ubuntu-latest
    container: IMAGE
    steps:
      - uses: actions/checkout@v4
      - name: grade
        run: phonglab grade . --out report --junit report/junit.xml --json report/results.json
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: phonglab-report
          path: report
      - uses: mikepenz/action-junit-report@v4
        if: always()
        with:
          report_paths: report/junit.xml

# GitLab CI, class-wide: in the course's grading project. Each student's project path is one entry of the
# matrix (parallel:matrix, up to 200 a job); each job clones and grades it apart, and the summary job joins
# their results into the summary one call would write. CLASS_TOKEN is a CI/CD variable with read access to
# the students' projects.
stages: [grade, summary]
grade:
  stage: grade
  image: IMAGE
  parallel:
    matrix:
      - STUDENT: [course/lab8-student-one, course/lab8-student-two]
  # The image holds phonglab and lavapipe only; this job also clones, so it adds git first.
  before_script:
    - apt-get update -qq && apt-get install -y -qq --no-install-recommends git ca-certificates >/dev/null
  script:
    - git clone --depth 1 "https://oauth2:${CLASS_TOKEN}@${CI_SERVER_HOST}/${STUDENT}.git" submission
    - phonglab grade submission --out "report/$(echo "$STUDENT" | tr / -)" --json "results/$(echo "$STUDENT" | tr / -).json" || true
  artifacts:
    when: always
    paths:
      - results/
      - report/
summary:
  stage: summary
  image: IMAGE
  script:
    - phonglab grade --summary results/*.json --out summary --junit summary/junit.xml --json summary/results.json
  artifacts:
    when: always
    paths:
      - summary/
    reports:
      junit: summary/junit.xml

# GitLab CI: .gitlab-ci.yml in the template project each student forks (or in the group's CI configuration).
# The job runs in the grading image, grades the project as pushed, keeps the report folder and shows the JUnit
# file's states in the merge request's test view. Replace IMAGE with the course's registry path of the image.
grade:
  image: IMAGE
  script:
    - phonglab grade . --out report --junit report/junit.xml --json report/results.json
  artifacts:
    when: always
    paths:
      - report/
    reports:
      junit: report/junit.xml

"""The classroom tools: the assignment's contract as checks, and the
grader that puts a student's files (or a class's) to it.

    python -m classroom.grade STUDENT_DIR
"""

"""A kick from set-up to result.

The validated set-up, the interactive session and the result record.
"""

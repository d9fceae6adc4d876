# A misspelt top-level key: 'wrold' for 'world'.
name: typo
wrold:
  collision_objects: []

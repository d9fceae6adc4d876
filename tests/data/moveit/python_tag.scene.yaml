# A YAML tag that a full loader would execute; safe_load refuses it.
name: !!python/object/apply:os.system ["echo pwned"]

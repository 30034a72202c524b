# expect: invalid YAML at line
name: bad
ego: {id: ego

names:
  0: person
  1: car
nc: 2

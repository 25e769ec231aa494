<annotation>
  <object><name>person</name><bndbox><xmin>10</xmin><ymin>abc</ymin><xmax>50</xmax><ymax>80</ymax></bndbox></object>
</annotation>

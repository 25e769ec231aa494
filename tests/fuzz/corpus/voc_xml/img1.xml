<annotation>
  <filename>img1.jpg</filename>
  <object><name>person</name><difficult>0</difficult><bndbox><xmin>10</xmin><ymin>20</ymin><xmax>50</xmax><ymax>80</ymax></bndbox></object>
  <object><name>person</name><difficult>1</difficult><bndbox><xmin>100</xmin><ymin>100</ymin><xmax>120</xmax><ymax>130</ymax></bndbox></object>
</annotation>

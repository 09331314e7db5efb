<?xml version="1.0" encoding="UTF-8"?>
<?mso-application progid="Excel.Sheet"?><Workbook xmlns="urn:schemas-microsoft-com:office:spreadsheet" xmlns:o="urn:schemas-microsoft-com:office:office" xmlns:x="urn:schemas-microsoft-com:office:excel" xmlns:ss="urn:schemas-microsoft-com:office:spreadsheet" xmlns:html="http://www.w3.org/TR/REC-html40">
  <DocumentProperties xmlns="urn:schemas-microsoft-com:office:office">
    <Title>sample</Title>
  </DocumentProperties>
  <ExcelWorkbook xmlns="urn:schemas-microsoft-com:office:excel">
    <WindowHeight>12270</WindowHeight>
    <WindowWidth>14955</WindowWidth>
    <WindowTopX>720</WindowTopX>
    <WindowTopY>315</WindowTopY>
    <ProtectStructure>False</ProtectStructure>
    <ProtectWindows>False</ProtectWindows>
  </ExcelWorkbook>
  <Styles>
    <Style ss:ID="keyimages-title">
      <Alignment ss:Horizontal="Center" ss:Vertical="Bottom"/>
      <Borders>
        <Border ss:Position="Bottom" ss:LineStyle="Continuous" ss:Weight="1"/>
        <Border ss:Position="Left" ss:LineStyle="Continuous" ss:Weight="1"/>
        <Border ss:Position="Right" ss:LineStyle="Continuous" ss:Weight="1"/>
        <Border ss:Position="Top" ss:LineStyle="Continuous" ss:Weight="1"/>
      </Borders>
      <Interior ss:Color="#ccffcc" ss:Pattern="Solid"/>
    </Style>
    <Style ss:ID="chronos-title">
      <Alignment ss:Horizontal="Center" ss:Vertical="Bottom"/>
      <Borders>
        <Border ss:Position="Bottom" ss:LineStyle="Continuous" ss:Weight="1"/>
        <Border ss:Position="Left" ss:LineStyle="Continuous" ss:Weight="1"/>
        <Border ss:Position="Right" ss:LineStyle="Continuous" ss:Weight="1"/>
        <Border ss:Position="Top" ss:LineStyle="Continuous" ss:Weight="1"/>
      </Borders>
      <Interior ss:Color="#99ccff" ss:Pattern="Solid"/>
    </Style>
    <Style ss:ID="track-title">
      <Alignment ss:Horizontal="Center" ss:Vertical="Bottom"/>
      <Borders>
        <Border ss:Position="Bottom" ss:LineStyle="Continuous" ss:Weight="1"/>
        <Border ss:Position="Left" ss:LineStyle="Continuous" ss:Weight="1"/>
        <Border ss:Position="Right" ss:LineStyle="Continuous" ss:Weight="1"/>
        <Border ss:Position="Top" ss:LineStyle="Continuous" ss:Weight="1"/>
      </Borders>
      <Interior ss:Color="#cc99ff" ss:Pattern="Solid"/>
    </Style>
    <Style ss:ID="data">
      <Borders>
        <Border ss:Position="Bottom" ss:LineStyle="Continuous" ss:Weight="1"/>
        <Border ss:Position="Left" ss:LineStyle="Continuous" ss:Weight="1"/>
        <Border ss:Position="Right" ss:LineStyle="Continuous" ss:Weight="1"/>
        <Border ss:Position="Top" ss:LineStyle="Continuous" ss:Weight="1"/>
      </Borders>
      <Interior ss:Color="#ffffff" ss:Pattern="Solid"/>
    </Style>
    <Style ss:ID="header">
      <Alignment ss:Horizontal="Center" ss:Vertical="Bottom"/>
      <Borders>
        <Border ss:Position="Bottom" ss:LineStyle="Continuous" ss:Weight="1"/>
        <Border ss:Position="Left" ss:LineStyle="Continuous" ss:Weight="1"/>
        <Border ss:Position="Right" ss:LineStyle="Continuous" ss:Weight="1"/>
        <Border ss:Position="Top" ss:LineStyle="Continuous" ss:Weight="1"/>
      </Borders>
      <Interior ss:Color="#C0C0C0" ss:Pattern="Solid"/>
    </Style>
  </Styles>
  <Worksheet ss:Name="sample">
    <Table x:FullColumns="1" x:FullRows="1" ss:DefaultColumnWidth="60">
      <Row>
        <Cell>
          <Data ss:Type="String"/>
        </Cell>
      </Row>
      <Row>
        <Cell ss:MergeAcross="1" ss:StyleID="keyimages-title">
          <Data ss:Type="String">Key Images</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">Title</Data>
        </Cell>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">Time</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">comments</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:00:53</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">labels</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:01:18</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">pencils</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:01:70</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">lines</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:02:29</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">circles</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:02:97</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">crossmarks</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:03:54</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">angles</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:04:10</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:05:34</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:05:34</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:05:36</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:05:36</Data>
        </Cell>
      </Row>
      <Row>
        <Cell>
          <Data ss:Type="String"/>
        </Cell>
      </Row>
      <Row>
        <Cell ss:MergeAcross="3" ss:StyleID="keyimages-title">
          <Data ss:Type="String">Points</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">X</Data>
        </Cell>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">Y</Data>
        </Cell>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">Time</Data>
        </Cell>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">Key Image</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">261.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">-54.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:03:54</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">crossmarks</Data>
        </Cell>
      </Row>
      <Row>
        <Cell>
          <Data ss:Type="String"/>
        </Cell>
      </Row>
      <Row>
        <Cell ss:MergeAcross="2" ss:StyleID="keyimages-title">
          <Data ss:Type="String">Lines</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">Length (px)</Data>
        </Cell>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">Time</Data>
        </Cell>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">Key Image</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">97.31</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:02:29</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">lines</Data>
        </Cell>
      </Row>
      <Row>
        <Cell>
          <Data ss:Type="String"/>
        </Cell>
      </Row>
      <Row>
        <Cell ss:MergeAcross="2" ss:StyleID="keyimages-title">
          <Data ss:Type="String">Angles</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">Value</Data>
        </Cell>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">Time</Data>
        </Cell>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">Key Image</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">180</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:04:10</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">angles</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">90</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:04:10</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">angles</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">270</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:04:10</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">angles</Data>
        </Cell>
      </Row>
      <Row>
        <Cell>
          <Data ss:Type="String"/>
        </Cell>
      </Row>
      <Row>
        <Cell ss:MergeAcross="1" ss:StyleID="chronos-title">
          <Data ss:Type="String">Stopwatches</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">Label</Data>
        </Cell>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">Duration</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">default</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">countdown</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:00:22</Data>
        </Cell>
      </Row>
      <Row>
        <Cell>
          <Data ss:Type="String"/>
        </Cell>
      </Row>
      <Row>
        <Cell ss:MergeAcross="2" ss:StyleID="track-title">
          <Data ss:Type="String">Track</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">Label :</Data>
        </Cell>
        <Cell ss:MergeAcross="1" ss:StyleID="data">
          <Data ss:Type="String">Traj</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:MergeAcross="2" ss:StyleID="header">
          <Data ss:Type="String">Coords (x,y:px; t:time)</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">x</Data>
        </Cell>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">y</Data>
        </Cell>
        <Cell ss:StyleID="header">
          <Data ss:Type="String">t</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">0.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">0.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:00:00</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">342.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">-8.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:00:02</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">348.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">219.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:00:03</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">3.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">226.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:00:05</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">-61.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">302.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:00:07</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">411.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">294.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:00:08</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">402.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">-84.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:00:10</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">-66.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">-73.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:00:12</Data>
        </Cell>
      </Row>
      <Row>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">-110.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="Number">206.00</Data>
        </Cell>
        <Cell ss:StyleID="data">
          <Data ss:Type="String">0:00:00:13</Data>
        </Cell>
      </Row>
    </Table>
  </Worksheet>
</Workbook>
